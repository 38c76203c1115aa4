#include "io/ply_header.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "io/text_words.h"
#include "uos/core/error.h"

namespace uos::detail {
namespace {

std::string canonical_type(const std::string& t) {
    if (t == "int8") return "char";
    if (t == "uint8") return "uchar";
    if (t == "int16") return "short";
    if (t == "uint16") return "ushort";
    if (t == "int32") return "int";
    if (t == "uint32") return "uint";
    if (t == "float32") return "float";
    if (t == "float64") return "double";
    return t;
}

/// One header line (without its end of line), at most @p cap characters; false at the end
/// of the file or when the line is longer (a binary file that is not PLY).
bool header_line(std::istream& is, std::string& line, std::size_t cap) {
    line.clear();
    for (;;) {
        const int c = is.get();
        if (c == std::char_traits<char>::eof()) return !line.empty();
        if (c == '\n') break;
        if (line.size() >= cap) return false;
        line.push_back(static_cast<char>(c));
    }
    if (!line.empty() && line.back() == '\r') line.pop_back();
    return true;
}

}  // namespace

std::size_t ply_type_size(const std::string& t) {
    if (t == "char" || t == "uchar") return 1;
    if (t == "short" || t == "ushort") return 2;
    if (t == "int" || t == "uint" || t == "float") return 4;
    if (t == "double") return 8;
    return 0;
}

PlyHeader read_ply_header(const std::string& path) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) throw Error(path + ": no such file");
    if (std::filesystem::is_directory(path, ec)) throw Error(path + ": is a folder, not a PLY file");
    std::ifstream is(path, std::ios::binary);
    if (!is) throw Error(path + ": cannot open");
    const std::string not_ply = path + ": not a PLY file";
    std::string line;
    if (!header_line(is, line, 64)) throw Error(not_ply);
    {
        std::istringstream words(line);
        std::string w, rest;
        if (!(words >> w) || w != "ply" || (words >> rest)) throw Error(not_ply);
    }
    PlyHeader h;
    std::size_t total = 0;
    for (std::size_t n = 2;; ++n) {
        if (!header_line(is, line, 1 << 16) || (total += line.size()) > (1u << 22))
            throw Error(not_ply + " (the header has no end_header line)");
        std::istringstream words(line);
        std::string keyword;
        if (!(words >> keyword)) continue;
        const std::string at = path + ": line " + std::to_string(n) + " of the PLY header: ";
        if (keyword == "end_header") {
            auto at_body = is.tellg();
            if (at_body < 0) {  // end_header was the file's last line, without a line end
                is.clear();
                is.seekg(0, std::ios::end);
                at_body = is.tellg();
            }
            h.body_offset = static_cast<std::uint64_t>(at_body);
            break;
        }
        if (keyword == "format") {
            std::string version;
            if (!(words >> h.format >> version) ||
                (h.format != "ascii" && h.format != "binary_little_endian" && h.format != "binary_big_endian"))
                throw Error(at + "unknown format " + quoted_text(line, 80));
            // 1.0 is the only PLY version there is; a later one would be a format we do not know.
            double number = 0;
            if (!parse_finite(version, number) || number != 1.0)
                throw Error(at + "PLY version " + quoted_text(version) + " is not 1.0, the version this reader knows");
        } else if (keyword == "comment") {
            h.comments.push_back(line.size() > 8 ? line.substr(8) : std::string());
        } else if (keyword == "element") {
            PlyElement e;
            std::string count;
            if (!(words >> e.name >> count) || count.find_first_not_of("0123456789") != std::string::npos)
                throw Error(at + quoted_text(line, 80) + " is not 'element NAME COUNT'");
            e.count = std::strtoull(count.c_str(), nullptr, 10);
            h.elements.push_back(e);
        } else if (keyword == "property") {
            if (h.elements.empty()) throw Error(at + "a property before any element");
            PlyProperty p;
            std::string type;
            if (!(words >> type)) throw Error(at + quoted_text(line, 80) + " is not 'property TYPE NAME'");
            if (type == "list") {
                std::string count_type, item_type;
                if (!(words >> count_type >> item_type >> p.name))
                    throw Error(at + quoted_text(line, 80) + " is not 'property list TYPE TYPE NAME'");
                p.type = "list";
                p.count_type = canonical_type(count_type);
                p.item_type = canonical_type(item_type);
                if (ply_type_size(p.count_type) == 0 || ply_type_size(p.item_type) == 0 || p.count_type == "float" ||
                    p.count_type == "double")
                    throw Error(at + quoted_text(line, 80) + ": unknown or non-integer list types");
            } else {
                if (!(words >> p.name)) throw Error(at + quoted_text(line, 80) + " is not 'property TYPE NAME'");
                p.type = canonical_type(type);
                if (ply_type_size(p.type) == 0) throw Error(at + "unknown property type '" + type + "'");
            }
            h.elements.back().properties.push_back(p);
        }
        // obj_info and other keywords are skipped, as CGAL does.
    }
    if (h.format.empty()) throw Error(path + ": the PLY header has no format line");
    return h;
}


}  // namespace uos::detail
