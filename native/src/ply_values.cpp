#include "ply_values.h"

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "uos/error.h"

namespace uos::detail {
namespace {

/// One binary value of canonical type @p type at @p p, as a double.
double decode(const unsigned char* p, const std::string& type, bool swap) {
    unsigned char b[8];
    const std::size_t n = ply_type_size(type);
    for (std::size_t i = 0; i < n; ++i) b[i] = swap ? p[n - 1 - i] : p[i];
    if (type == "char") return double(std::int8_t(b[0]));
    if (type == "uchar") return double(b[0]);
    if (type == "short") { std::int16_t v; std::memcpy(&v, b, 2); return v; }
    if (type == "ushort") { std::uint16_t v; std::memcpy(&v, b, 2); return v; }
    if (type == "int") { std::int32_t v; std::memcpy(&v, b, 4); return v; }
    if (type == "uint") { std::uint32_t v; std::memcpy(&v, b, 4); return v; }
    if (type == "float") { float v; std::memcpy(&v, b, 4); return v; }
    double v;
    std::memcpy(&v, b, 8);
    return v;
}

bool little_endian_host() {
    const std::uint16_t one = 1;
    unsigned char first;
    std::memcpy(&first, &one, 1);
    return first == 1;
}

}  // namespace

std::vector<std::vector<double>> read_ply_values(const std::string& path, const PlyHeader& h,
                                                 const PlyElement& element, const std::vector<std::string>& names) {
    std::vector<int> column(names.size(), -1);  // the property index of each name
    for (std::size_t k = 0; k < names.size(); ++k) {
        for (std::size_t p = 0; p < element.properties.size(); ++p)
            if (element.properties[p].name == names[k]) column[k] = int(p);
        if (column[k] < 0)
            throw Error(path + ": the PLY " + element.name + " elements have no '" + names[k] + "' property");
        if (element.properties[std::size_t(column[k])].type == "list")
            throw Error(path + ": the PLY property '" + names[k] + "' is a list, not a number");
    }
    std::error_code ec;
    const auto file_size = std::filesystem::file_size(path, ec);
    if (ec) throw Error(path + ": cannot read its size");
    const std::uint64_t body = file_size > h.body_offset ? file_size - h.body_offset : 0;
    const bool ascii = h.format == "ascii";
    // Every element takes at least a byte per property (ascii: a digit and a space, binary: its
    // size; a list at least its count): a count the file cannot hold is refused before any
    // allocation.
    for (const auto& e : h.elements) {
        std::uint64_t least = 0;
        for (const auto& p : e.properties) least += ascii ? 2 : ply_type_size(p.type == "list" ? p.count_type : p.type);
        if (least > 0 && e.count > body / least)
            throw Error(path + ": the header declares " + std::to_string(e.count) + " " + e.name +
                        " elements, more than its " + std::to_string(body) + " bytes of data can hold");
        if (&e == &element) break;
    }
    std::vector<std::vector<double>> out(names.size());
    for (auto& v : out) v.reserve(element.count);
    std::vector<double> row(element.properties.size());
    std::ifstream is(path, std::ios::binary);
    if (!is) throw Error(path + ": cannot open");
    is.seekg(std::streamoff(h.body_offset));

    const auto store = [&](std::uint64_t index) {
        for (std::size_t k = 0; k < names.size(); ++k) {
            const double v = row[std::size_t(column[k])];
            if (!std::isfinite(v))
                throw Error(path + ": " + element.name + " " + std::to_string(index) + " has a NaN or infinite '" +
                            names[k] + "'");
            out[k].push_back(v);
        }
    };
    const std::string truncated = path + ": the PLY data ends before the " + std::to_string(element.count) + " " +
                                  element.name + " elements the header declares";
    if (ascii) {
        std::string line;
        std::uint64_t line_number = 1;  // of the body; header lines are counted below
        {
            std::ifstream text(path, std::ios::binary);
            std::string l;
            while (text.tellg() < std::streamoff(h.body_offset) && std::getline(text, l)) ++line_number;
        }
        // Values are read as words, an element per line (as the PLY spec writes them).
        const auto word_value = [&](const std::string& w, std::uint64_t n) {
            char* end = nullptr;
            const double v = std::strtod(w.c_str(), &end);
            if (!end || end == w.c_str() || *end != '\0' || w.find_first_of("nNiI") != std::string::npos)
                throw Error(path + ": line " + std::to_string(n) + ": '" + w + "' is not a finite number");
            return v;
        };
        for (const auto& e : h.elements) {
            for (std::uint64_t i = 0; i < e.count; ++i) {
                if (!std::getline(is, line)) throw Error(truncated);
                const std::uint64_t n = line_number++;
                std::istringstream words(line);
                std::string w;
                for (std::size_t p = 0; p < e.properties.size(); ++p) {
                    const auto& prop = e.properties[p];
                    if (!(words >> w)) throw Error(path + ": line " + std::to_string(n) + ": too few values");
                    if (prop.type == "list") {
                        const double count = word_value(w, n);
                        if (!(count >= 0) || count != std::floor(count))
                            throw Error(path + ": line " + std::to_string(n) + ": a list count must be a whole number");
                        for (double c = 0; c < count; ++c)
                            if (!(words >> w)) throw Error(path + ": line " + std::to_string(n) + ": too few values");
                        continue;
                    }
                    // A float property holds a float: the text is rounded as a binary file stores it.
                    if (&e == &element)
                        row[p] = prop.type == "float" ? double(float(word_value(w, n))) : word_value(w, n);
                }
                if (&e == &element) store(i);
            }
            if (&e == &element) break;
        }
        return out;
    }
    const bool swap = (h.format == "binary_big_endian") == little_endian_host();
    std::vector<unsigned char> buffer;
    for (const auto& e : h.elements) {
        for (std::uint64_t i = 0; i < e.count; ++i) {
            for (std::size_t p = 0; p < e.properties.size(); ++p) {
                const auto& prop = e.properties[p];
                const std::string& type = prop.type == "list" ? prop.count_type : prop.type;
                unsigned char raw[8];
                if (!is.read(reinterpret_cast<char*>(raw), std::streamsize(ply_type_size(type)))) throw Error(truncated);
                const double v = decode(raw, type, swap);
                if (prop.type == "list") {
                    if (!(v >= 0)) throw Error(path + ": a negative list count in the PLY data");
                    const auto skip = std::uint64_t(v) * ply_type_size(prop.item_type);
                    if (skip > body) throw Error(truncated);
                    is.seekg(std::streamoff(skip), std::ios::cur);
                    continue;
                }
                if (&e == &element) row[p] = v;
            }
            if (&e == &element) store(i);
        }
        if (&e == &element) break;
    }
    if (!is) throw Error(truncated);
    return out;
}

}  // namespace uos::detail
