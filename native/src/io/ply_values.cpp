#include "io/ply_values.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "core/number_text.h"
#include "io/text_words.h"
#include "uos/core/error.h"

namespace uos::detail {
namespace {

enum class Type : unsigned char { i8, u8, i16, u16, i32, u32, f32, f64 };

Type type_of(const std::string& t) {
    if (t == "char") return Type::i8;
    if (t == "uchar") return Type::u8;
    if (t == "short") return Type::i16;
    if (t == "ushort") return Type::u16;
    if (t == "int") return Type::i32;
    if (t == "uint") return Type::u32;
    if (t == "float") return Type::f32;
    return Type::f64;  // the header admits no other type
}

std::size_t size_of(Type t) {
    switch (t) {
        case Type::i8: case Type::u8: return 1;
        case Type::i16: case Type::u16: return 2;
        case Type::i32: case Type::u32: case Type::f32: return 4;
        default: return 8;
    }
}

/// One binary value at @p p (already in host byte order), as a double.
double decode(const unsigned char* b, Type t) {
    switch (t) {
        case Type::i8: return double(std::int8_t(b[0]));
        case Type::u8: return double(b[0]);
        case Type::i16: { std::int16_t v; std::memcpy(&v, b, 2); return v; }
        case Type::u16: { std::uint16_t v; std::memcpy(&v, b, 2); return v; }
        case Type::i32: { std::int32_t v; std::memcpy(&v, b, 4); return v; }
        case Type::u32: { std::uint32_t v; std::memcpy(&v, b, 4); return v; }
        case Type::f32: { float v; std::memcpy(&v, b, 4); return v; }
        default: { double v; std::memcpy(&v, b, 8); return v; }
    }
}

/// Whether the ascii value @p v is one a property of type @p t can hold: any number for the
/// float types, a whole number in range for the integer ones.
bool holds(Type t, double v) {
    if (t == Type::f32 || t == Type::f64) return true;
    if (v != std::floor(v)) return false;
    switch (t) {
        case Type::i8: return v >= -128 && v <= 127;
        case Type::u8: return v >= 0 && v <= 255;
        case Type::i16: return v >= -32768 && v <= 32767;
        case Type::u16: return v >= 0 && v <= 65535;
        case Type::i32: return v >= -2147483648.0 && v <= 2147483647.0;
        default: return v >= 0 && v <= 4294967295.0;
    }
}

bool little_endian_host() {
    const std::uint16_t one = 1;
    unsigned char first;
    std::memcpy(&first, &one, 1);
    return first == 1;
}

/// A property as the body reader needs it: its types, and where its value goes.
struct Column {
    bool list = false;
    Type type = Type::f64, item = Type::f64;  ///< scalar type or list count type; list item type
    int slot = -1;                            ///< scalar: index into the requested names; -1 skipped
    bool wanted_list = false;
    const PlyProperty* property = nullptr;    ///< for the messages
};

/// Buffered binary reads of the body.
class Bytes {
public:
    Bytes(const std::string& path, std::uint64_t offset) : is_(path, std::ios::binary) {
        is_.seekg(std::streamoff(offset));
    }
    bool good() const { return static_cast<bool>(is_); }
    bool read(unsigned char* dst, std::size_t n) {
        for (std::size_t k = 0; k < n; ++k) {
            if (pos_ == len_ && !fill()) return false;
            dst[k] = buf_[pos_++];
        }
        return true;
    }
    bool skip(std::uint64_t n) {
        while (n > 0) {
            if (pos_ == len_ && !fill()) return false;
            const std::uint64_t step = std::min<std::uint64_t>(n, len_ - pos_);
            pos_ += std::size_t(step);
            n -= step;
        }
        return true;
    }
    /// Bytes left after the current position (reads to the end).
    std::uint64_t rest() {
        std::uint64_t n = len_ - pos_;
        pos_ = len_;
        while (fill()) {
            n += len_;
            pos_ = len_;
        }
        return n;
    }

private:
    bool fill() {
        is_.read(reinterpret_cast<char*>(buf_), sizeof buf_);
        len_ = std::size_t(is_.gcount());
        pos_ = 0;
        return len_ > 0;
    }
    std::ifstream is_;
    unsigned char buf_[1 << 16];
    std::size_t pos_ = 0, len_ = 0;
};

/// The next word of @p words as a finite number; false when the line has no more words.
/// Throws for a word that is not a finite number.
bool next_number(Words& words, double& v, const std::string& where) {
    std::string_view w;
    if (!words.next(w)) return false;
    if (!parse_finite(w, v)) throw Error(where + quoted_text(w) + " is not a finite number");
    return true;
}

}  // namespace

std::vector<PlyElementValues> read_ply_body(const std::string& path, const PlyHeader& h,
                                            const std::vector<PlyColumns>& wanted) {
    const std::size_t ne = h.elements.size();
    std::vector<std::vector<Column>> columns(ne);
    std::vector<PlyElementValues> out(ne);
    for (std::size_t e = 0; e < ne; ++e) {
        const PlyElement& el = h.elements[e];
        const PlyColumns none;
        const PlyColumns& want = e < wanted.size() ? wanted[e] : none;
        for (const auto& p : el.properties) {
            Column c;
            c.list = p.type == "list";
            c.type = type_of(c.list ? p.count_type : p.type);
            if (c.list) c.item = type_of(p.item_type);
            c.property = &p;
            columns[e].push_back(c);
        }
        for (std::size_t k = 0; k < want.scalars.size(); ++k) {
            const auto* p = el.property(want.scalars[k]);
            if (!p) throw Error(path + ": the PLY " + el.name + " elements have no '" + want.scalars[k] + "' property");
            if (p->type == "list") throw Error(path + ": the PLY property '" + want.scalars[k] + "' is a list, not a number");
            auto& column = columns[e][std::size_t(p - el.properties.data())];
            // One slot per property: a name asked for twice would leave its first vector empty.
            if (column.slot >= 0) throw Error(path + ": the PLY property '" + want.scalars[k] + "' is asked for twice");
            column.slot = int(k);
        }
        if (!want.list.empty()) {
            const auto* p = el.property(want.list);
            if (!p) throw Error(path + ": the PLY " + el.name + " elements have no '" + want.list + "' property");
            if (p->type != "list") throw Error(path + ": the PLY property '" + want.list + "' is a number, not a list");
            columns[e][std::size_t(p - el.properties.data())].wanted_list = true;
        }
        out[e].scalars.resize(want.scalars.size());
    }

    std::error_code ec;
    const auto file_size = std::filesystem::file_size(path, ec);
    if (ec) throw Error(path + ": cannot read its size");
    const std::uint64_t body = file_size > h.body_offset ? file_size - h.body_offset : 0;
    const bool ascii = h.format == "ascii";
    // Every element takes at least a byte per property (ascii: a digit and a space, binary: its
    // size; a list at least its count): a count the file cannot hold is refused before any
    // allocation. The last ascii value needs no space after it: one byte more room.
    const std::uint64_t room = ascii ? body + 1 : body;
    std::uint64_t claimed = 0;
    for (std::size_t e = 0; e < ne; ++e) {
        std::uint64_t least = 0;
        for (const auto& c : columns[e]) least += ascii ? 2 : size_of(c.type);
        const auto& el = h.elements[e];
        if (least > 0 && el.count > (room - std::min(room, claimed)) / least)
            throw Error(path + ": the header declares " + std::to_string(el.count) + " " + el.name +
                        " elements, more than its " + std::to_string(body) + " bytes of data can hold");
        claimed += el.count * least;
    }
    for (std::size_t e = 0; e < ne; ++e) {
        for (auto& v : out[e].scalars) v.reserve(h.elements[e].count);
        for (const auto& c : columns[e])
            if (c.wanted_list) {
                out[e].list_start.reserve(h.elements[e].count + 1);
                out[e].list_start.push_back(0);
            }
    }
    const auto truncated = [&](const PlyElement& el) {
        return Error(path + ": the PLY data ends before the " + std::to_string(el.count) + " " + el.name +
                     " elements the header declares");
    };
    const auto store = [&](std::size_t e, int slot, std::uint64_t index, double v) {
        if (!std::isfinite(v))
            throw Error(path + ": " + h.elements[e].name + " " + std::to_string(index) + " has a NaN or infinite '" +
                        wanted[e].scalars[std::size_t(slot)] + "'");
        out[e].scalars[std::size_t(slot)].push_back(v);
    };

    if (ascii) {
        TextLines text(path);
        text.skip_to(h.body_offset);  // the header, counted in the line numbers
        std::string_view line;
        for (std::size_t e = 0; e < ne; ++e) {
            const PlyElement& el = h.elements[e];
            PlyElementValues& o = out[e];
            if (columns[e].empty()) continue;  // no properties: no lines (as in binary)
            for (std::uint64_t i = 0; i < el.count; ++i) {
                if (!text.next_nonblank(line, false)) throw truncated(el);
                const std::string where = path + ": line " + std::to_string(text.number()) + ": ";
                Words words(line);
                double v;
                // A value read must be one its type holds (binary values are by construction).
                const auto check = [&](const Column& c, Type t, double x) {
                    if (!holds(t, x))
                        throw Error(where + "'" + number_text(x, 10) + "' is not a whole number that the " +
                                    (c.list ? c.property->item_type : c.property->type) + " property " +
                                    quoted_text(c.property->name) + " can hold");
                };
                for (const Column& c : columns[e]) {
                    if (!next_number(words, v, where))
                        throw Error(where + "too few values for a " + el.name + " element");
                    if (!c.list) {
                        // A float property holds a float: the text is rounded as a binary file stores it.
                        if (c.slot >= 0) {
                            check(c, c.type, v);
                            store(e, c.slot, i, c.type == Type::f32 ? double(float(v)) : v);
                        }
                        continue;
                    }
                    if (!(v >= 0) || v != std::floor(v) || v > double(line.size()))
                        throw Error(where + "a list count must be a whole number no larger than the line");
                    for (std::uint64_t k = 0; k < std::uint64_t(v); ++k) {
                        double item;
                        if (!next_number(words, item, where))
                            throw Error(where + "too few values for a " + el.name + " element");
                        if (c.wanted_list) {
                            check(c, c.item, item);
                            o.list_items.push_back(item);
                        }
                    }
                    if (c.wanted_list) o.list_start.push_back(o.list_items.size());
                }
                double extra;
                if (next_number(words, extra, where))
                    throw Error(where + "more values than the " + std::to_string(el.properties.size()) +
                                " properties of a " + el.name + " element (one element per line)");
            }
        }
        if (text.next_nonblank(line, false))
            throw Error(path + ": line " + std::to_string(text.number()) +
                        ": data after the elements the header declares (is a count in the header too small?)");
        return out;
    }

    const bool swap = (h.format == "binary_big_endian") == little_endian_host();
    Bytes bytes(path, h.body_offset);
    if (!bytes.good()) throw Error(path + ": cannot open");
    unsigned char raw[8];
    const auto value = [&](Type t, double& v) {
        const std::size_t n = size_of(t);
        if (!bytes.read(raw, n)) return false;
        if (swap)
            for (std::size_t k = 0; k < n / 2; ++k) std::swap(raw[k], raw[n - 1 - k]);
        v = decode(raw, t);
        return true;
    };
    for (std::size_t e = 0; e < ne; ++e) {
        const PlyElement& el = h.elements[e];
        PlyElementValues& o = out[e];
        // An element without properties takes no bytes however many there are (a count of
        // 1e19 must not be a loop).
        if (columns[e].empty()) continue;
        for (std::uint64_t i = 0; i < el.count; ++i) {
            for (const Column& c : columns[e]) {
                double v;
                if (!value(c.type, v)) throw truncated(el);
                if (!c.list) {
                    if (c.slot >= 0) store(e, c.slot, i, v);
                    continue;
                }
                if (!(v >= 0)) throw Error(path + ": a negative list count in " + el.name + " " + std::to_string(i));
                if (!(v <= double(body))) throw truncated(el);  // also keeps the cast below defined
                const auto count = std::uint64_t(v);
                if (!c.wanted_list) {
                    if (count * size_of(c.item) > body || !bytes.skip(count * size_of(c.item))) throw truncated(el);
                    continue;
                }
                if (count * size_of(c.item) > body) throw truncated(el);
                for (std::uint64_t k = 0; k < count; ++k) {
                    double item;
                    if (!value(c.item, item)) throw truncated(el);
                    o.list_items.push_back(item);
                }
                o.list_start.push_back(o.list_items.size());
            }
        }
    }
    if (const std::uint64_t rest = bytes.rest(); rest > 0)
        throw Error(path + ": " + std::to_string(rest) +
                    " bytes after the elements the header declares (is a count in the header too small?)");
    return out;
}

std::vector<std::vector<double>> read_ply_values(const std::string& path, const PlyHeader& h,
                                                 const PlyElement& element, const std::vector<std::string>& names) {
    std::vector<PlyColumns> wanted(h.elements.size());
    const std::size_t e = std::size_t(&element - h.elements.data());
    wanted[e].scalars = names;
    return std::move(read_ply_body(path, h, wanted)[e].scalars);
}

}  // namespace uos::detail
