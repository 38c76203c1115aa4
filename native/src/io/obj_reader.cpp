#include "io/mesh_file_readers.h"
#include "io/text_words.h"
#include "uos/core/error.h"

namespace uos::detail {

TriangleMesh read_obj_mesh(const std::string& path) {
    TextLines text(path);
    TriangleMesh mesh;
    std::string joined;  // a statement continued over lines ending in '\'
    std::string_view line, w;
    std::vector<long long> corners;
    std::uint64_t first_line = 0;
    while (text.next(line)) {
        const std::uint64_t number = text.number();
        if (!line.empty() && line.back() == '\\') {
            if (joined.empty()) first_line = number;
            joined.append(line.substr(0, line.size() - 1)).push_back(' ');
            continue;
        }
        if (!joined.empty()) {
            joined.append(line);
            line = joined;
        } else {
            first_line = number;
        }
        const std::string at = path + ": line " + std::to_string(first_line) + ": ";
        Words words(line);
        if (words.next(w)) {
            if (w == "v") {
                double x[3];
                for (double& c : x) {
                    if (!words.next(w)) throw Error(at + "a vertex needs x, y and z");
                    if (!parse_finite(w, c))
                        throw Error(at + quoted_text(w) + " is not a finite number");
                }
                // What follows (w, or a colour) is not read.
                if (mesh.vertices.size() == 0xFFFFFFFFu) throw Error(at + "more than 2^32 - 1 vertices");
                mesh.vertices.emplace_back(x[0], x[1], x[2]);
            } else if (w == "f" || w == "fo") {
                corners.clear();
                while (words.next(w)) {
                    // v, v/vt, v//vn or v/vt/vn: the vertex is the first number, counted from 1,
                    // or from the end when negative.
                    const std::string_view index = w.substr(0, w.find('/'));
                    long long c;
                    if (!parse_integer(index, c) || c == 0)
                        throw Error(at + quoted_text(w) +
                                    " is not a vertex reference (1, 2, ... or -1, -2, ... from the last)");
                    // Checked here, in the file's own numbering (add_polygon's counts from 0).
                    const auto n = static_cast<long long>(mesh.vertices.size());
                    if (c > n || -c > n)
                        throw Error(at + quoted_text(w) + " refers to vertex " + std::to_string(c) + " but " +
                                    std::to_string(n) + " vertices come before this line (OBJ counts from 1)");
                    corners.push_back(c > 0 ? c - 1 : n + c);
                }
                add_polygon(mesh, corners, at);
            }
            // vt, vn, g, o, s, usemtl, mtllib, l, p and the free-form statements carry no solid.
        }
        joined.clear();
    }
    if (!joined.empty()) throw Error(path + ": the last line ends in '\\' (a continuation with nothing after it)");
    return mesh;
}

}  // namespace uos::detail
