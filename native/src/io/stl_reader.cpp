#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>

#include "io/corner_index.h"
#include "io/mesh_file_readers.h"
#include "io/text_words.h"
#include "uos/core/error.h"

namespace uos::detail {
namespace {

bool keyword(std::string_view w, const char* k) {
    const std::size_t n = std::strlen(k);
    if (w.size() != n) return false;
    for (std::size_t i = 0; i < n; ++i)
        if (std::tolower(static_cast<unsigned char>(w[i])) != k[i]) return false;
    return true;
}

TriangleMesh read_binary(const std::string& path, const std::string& bytes, std::uint32_t count) {
    TriangleMesh mesh;
    CornerIndex corner(mesh);
    std::vector<long long> corners(3);
    for (std::size_t t = 0; t < count; ++t) {
        const char* record = bytes.data() + 84 + 50 * t + 12;  // after the normal
        for (int k = 0; k < 3; ++k) {
            float x[3];
            std::memcpy(x, record + 12 * k, 12);
            if (!std::isfinite(x[0]) || !std::isfinite(x[1]) || !std::isfinite(x[2]))
                throw Error(path + ": triangle " + std::to_string(t) + " has a NaN or infinite coordinate");
            corners[std::size_t(k)] = corner(x[0], x[1], x[2]);
        }
        add_polygon(mesh, corners, path + ": triangle " + std::to_string(t) + ": ");
    }
    return mesh;
}

TriangleMesh read_ascii(const std::string& path) {
    TextLines text(path);
    TriangleMesh mesh;
    CornerIndex corner(mesh);
    std::string_view line, w;
    Words words(line);
    // The words of the file in order, across lines (solid's and endsolid's names excepted).
    const auto word = [&](std::string_view& out) {
        while (!words.next(out)) {
            if (!text.next(line, false)) return false;
            words = Words(line);
        }
        return true;
    };
    const auto at = [&] { return path + ": line " + std::to_string(text.number()) + ": "; };
    const auto expect = [&](const char* k) {
        if (!word(w)) throw Error(path + ": the file ends where '" + k + "' should be");
        if (!keyword(w, k))
            throw Error(at() + "'" + k + "' expected, not " + quoted_text(w));
    };
    const auto number = [&] {
        double v;
        if (!word(w)) throw Error(path + ": the file ends inside a facet");
        if (!parse_finite(w, v)) throw Error(at() + quoted_text(w) + " is not a finite number");
        return v;
    };
    std::vector<long long> corners;
    bool any_solid = false;
    while (word(w)) {
        if (!keyword(w, "solid"))
            throw Error(at() + "'solid' expected, not " + quoted_text(w));
        any_solid = true;
        words = Words(std::string_view());  // the rest of the line is the solid's name
        for (;;) {
            if (!word(w)) throw Error(path + ": the file ends before 'endsolid'");
            if (keyword(w, "endsolid")) {
                words = Words(std::string_view());  // its name
                break;
            }
            if (!keyword(w, "facet"))
                throw Error(at() + "'facet' or 'endsolid' expected, not " + quoted_text(w));
            const std::string facet_at = at();
            expect("normal");
            // The normal is not used (the corners' order says the facet's side), so its three
            // words need not be finite numbers: exporters write NaN normals for degenerate
            // facets, as binary STL may.
            int normal_words = 0;
            for (;;) {
                if (!word(w)) throw Error(path + ": the file ends inside a facet");
                if (keyword(w, "outer")) break;
                if (++normal_words > 3)
                    throw Error(at() + "'outer' expected after the facet's normal, not " + quoted_text(w));
            }
            if (normal_words != 3)
                throw Error(facet_at + "the facet's normal has " + std::to_string(normal_words) +
                            " components, not 3");
            expect("loop");
            corners.clear();
            for (;;) {
                if (!word(w)) throw Error(path + ": the file ends inside a facet");
                if (keyword(w, "endloop")) break;
                if (!keyword(w, "vertex"))
                    throw Error(at() + "'vertex' or 'endloop' expected, not " + quoted_text(w));
                const double x = number(), y = number(), z = number();
                corners.push_back(corner(x, y, z));
            }
            expect("endfacet");
            add_polygon(mesh, corners, facet_at);
        }
    }
    if (!any_solid) throw Error(path + ": the file is empty");
    return mesh;
}

}  // namespace

TriangleMesh read_stl_mesh(const std::string& path) {
    const std::string bytes = TextLines(path).text();
    std::uint32_t count = 0;
    if (bytes.size() >= 84) std::memcpy(&count, bytes.data() + 80, 4);
    const bool sized_binary = bytes.size() >= 84 && bytes.size() == 84 + 50 * std::uint64_t(count);
    std::size_t lead = 0;
    while (lead < bytes.size() && std::isspace(static_cast<unsigned char>(bytes[lead]))) ++lead;
    const bool says_solid = bytes.size() - lead >= 5 && keyword(std::string_view(bytes).substr(lead, 5), "solid");
    // Binary files may start with "solid" too: text is text all through its first 512 bytes.
    const bool text = says_solid && std::all_of(bytes.begin(), bytes.begin() + std::min<std::size_t>(512, bytes.size()),
                                                [](unsigned char c) { return c >= 32 || std::isspace(c); }) &&
                      (!sized_binary || bytes.find("facet") != std::string::npos);
    if (text) return read_ascii(path);
    if (sized_binary) return read_binary(path, bytes, count);
    if (bytes.size() < 84) throw Error(path + ": not an STL file (too short for a binary STL, and not 'solid' text)");
    throw Error(path + ": not an STL file: a binary STL of " + std::to_string(count) + " triangles is " +
                std::to_string(84 + 50 * std::uint64_t(count)) + " bytes, this file is " +
                std::to_string(bytes.size()));
}

}  // namespace uos::detail
