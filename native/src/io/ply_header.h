// The PLY header read as text, before anything trusts it (internal to the library).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace uos::detail {

struct PlyProperty {
    std::string type;  ///< canonical: char uchar short ushort int uint float double, or "list"
    std::string name;
    std::string count_type, item_type;  ///< of a list (canonical types)
};

struct PlyElement {
    std::string name;
    unsigned long long count = 0;
    std::vector<PlyProperty> properties;

    const PlyProperty* property(const std::string& n) const {
        for (const auto& p : properties)
            if (p.name == n) return &p;
        return nullptr;
    }
};

struct PlyHeader {
    std::string format;
    std::vector<PlyElement> elements;
    std::vector<std::string> comments;  ///< the text after "comment "
    std::uint64_t body_offset = 0;      ///< where the body starts, bytes from the file's start

    const PlyElement* element(const char* a, const char* b) const {
        for (const auto& e : elements)
            if (e.name == a || e.name == b) return &e;
        return nullptr;
    }
    const PlyElement* vertices() const { return element("vertex", "vertices"); }
};

/// @brief The header of the PLY file @p path.
/// @throws uos::Error naming the file (and the header line) when it is not a PLY file, a
/// line is malformed, a property comes before any element or a type is unknown.
PlyHeader read_ply_header(const std::string& path);

/// @brief Bytes one value of the canonical PLY type @p type takes (0 for an unknown type).
std::size_t ply_type_size(const std::string& type);

}  // namespace uos::detail
