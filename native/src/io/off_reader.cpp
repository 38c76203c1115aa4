#include <cctype>
#include <cmath>

#include "io/mesh_file_readers.h"
#include "io/text_words.h"
#include "uos/core/error.h"

namespace uos::detail {

TriangleMesh read_off_mesh(const std::string& path) {
    TextLines text(path);
    std::string_view line, w;
    const auto at = [&] { return path + ": line " + std::to_string(text.number()) + ": "; };
    if (!text.next_nonblank(line)) throw Error(path + ": the file is empty (an OFF file starts with OFF)");
    Words words(line);
    words.next(w);
    // The keyword: [ST][C][N][4][n]OFF, with per-vertex texture coordinates, colours, normals,
    // a homogeneous coordinate or a dimension; only the position is read.
    std::string_view kind = w;
    const bool homogeneous = kind.size() >= 4 && kind.substr(kind.size() - 4) == "4OFF";
    const bool dimension = kind.size() >= 4 && kind.substr(kind.size() - 4) == "nOFF";
    if (kind.size() < 3 || kind.substr(kind.size() - 3) != "OFF" ||
        kind.substr(0, kind.size() - 3).find_first_not_of("STCN4n") != std::string_view::npos)
        throw Error(path + ": not an OFF file (it should start with OFF, not " + quoted_text(w) + ")");
    std::string_view next;
    Words after = words;
    if (after.next(next) && next == "BINARY")
        throw Error(path + ": binary OFF is not read; save it as ascii OFF, PLY or OBJ");
    if (dimension) {
        if (!words.next(w) && (!text.next_nonblank(line) || !(words = Words(line)).next(w)))
            throw Error(at() + "the dimension of an nOFF file is missing");
        long long d;
        if (!parse_integer(w, d) || d != 3) throw Error(at() + "only 3-dimensional nOFF files are read");
    }
    // The counts: vertices, faces and (ignored) edges, on the keyword's line or the next.
    long long counts[2];
    for (int k = 0; k < 2; ++k) {
        while (!words.next(w)) {
            if (!text.next_nonblank(line)) throw Error(path + ": the vertex and face counts are missing");
            words = Words(line);
        }
        if (!parse_integer(w, counts[k]) || counts[k] < 0)
            throw Error(at() + quoted_text(w) + " is not a vertex or face count");
    }
    if (words.next(w)) {
        long long edges;
        if (!parse_integer(w, edges) || words.next(w)) throw Error(at() + "expected 'VERTICES FACES EDGES'");
    }
    // A line per vertex or face holds at least two bytes: refuse counts the file cannot hold.
    const auto bytes = static_cast<long long>(text.text().size());
    if (counts[0] > bytes / 2 || counts[1] > bytes / 2 || counts[0] > 0xFFFFFFFFLL)
        throw Error(path + ": the header declares " + std::to_string(counts[0]) + " vertices and " +
                    std::to_string(counts[1]) + " faces, more than its " + std::to_string(bytes) + " bytes can hold");

    TriangleMesh mesh;
    mesh.vertices.reserve(std::size_t(counts[0]));
    for (long long i = 0; i < counts[0]; ++i) {
        if (!text.next_nonblank(line))
            throw Error(path + ": the file ends after " + std::to_string(i) + " of its " + std::to_string(counts[0]) +
                        " vertices");
        Words v(line);
        double x[4] = {0, 0, 0, 1};
        for (int c = 0; c < (homogeneous ? 4 : 3); ++c) {
            if (!v.next(w)) throw Error(at() + "vertex " + std::to_string(i) + " needs x, y and z");
            if (!parse_finite(w, x[c]))
                throw Error(at() + quoted_text(w) + " is not a finite number");
        }
        if (homogeneous) {
            if (x[3] == 0) throw Error(at() + "vertex " + std::to_string(i) + " has w = 0 (a point at infinity)");
            for (int c = 0; c < 3; ++c) x[c] /= x[3];
            if (!(std::isfinite(x[0]) && std::isfinite(x[1]) && std::isfinite(x[2])))
                throw Error(at() + "vertex " + std::to_string(i) + " overflows when divided by its w (a coordinate becomes infinite)");
        }
        mesh.vertices.emplace_back(x[0], x[1], x[2]);
    }
    std::vector<long long> corners;
    for (long long f = 0; f < counts[1]; ++f) {
        if (!text.next_nonblank(line))
            throw Error(path + ": the file ends after " + std::to_string(f) + " of its " + std::to_string(counts[1]) +
                        " faces");
        Words words_f(line);
        long long n;
        words_f.next(w);
        if (!parse_integer(w, n) || n < 0) throw Error(at() + quoted_text(w) + " is not a corner count");
        corners.clear();
        for (long long k = 0; k < n; ++k) {
            long long c;
            if (!words_f.next(w)) throw Error(at() + "the face declares " + std::to_string(n) + " corners but lists " +
                                              std::to_string(k));
            if (!parse_integer(w, c)) throw Error(at() + quoted_text(w) + " is not a vertex index");
            corners.push_back(c);
        }
        // What follows is a colour (an index or 3-4 components), which is not read.
        add_polygon(mesh, corners, at());
    }
    if (text.next_nonblank(line))
        throw Error(at() + "data after the " + std::to_string(counts[1]) +
                    " faces the header declares (is the face count wrong?)");
    return mesh;
}

}  // namespace uos::detail
