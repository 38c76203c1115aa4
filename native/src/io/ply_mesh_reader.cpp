#include <cmath>

#include "io/mesh_file_readers.h"
#include "io/ply_header.h"
#include "io/ply_values.h"
#include "uos/core/error.h"

namespace uos::detail {

TriangleMesh read_ply_mesh(const std::string& path) {
    const PlyHeader h = read_ply_header(path);
    const PlyElement* vertex = h.vertices();
    if (!vertex) throw Error(path + ": the PLY file has no vertex element");
    const PlyElement* face = h.element("face", "faces");
    std::string corners_name;
    if (face)
        for (const char* n : {"vertex_indices", "vertex_index"})
            if (const auto* p = face->property(n); p && p->type == "list") corners_name = n;
    if (face && face->count > 0 && corners_name.empty())
        throw Error(path + ": the PLY faces have no 'vertex_indices' list");
    if (!face || face->count == 0)
        throw Error(path + ": the PLY file has no faces");
    std::vector<PlyColumns> wanted(h.elements.size());
    const auto vi = std::size_t(vertex - h.elements.data()), fi = std::size_t(face - h.elements.data());
    wanted[vi].scalars = {"x", "y", "z"};
    wanted[fi].list = corners_name;
    const auto body = read_ply_body(path, h, wanted);

    TriangleMesh mesh;
    const auto& xyz = body[vi].scalars;
    mesh.vertices.reserve(xyz[0].size());
    for (std::size_t i = 0; i < xyz[0].size(); ++i) mesh.vertices.emplace_back(xyz[0][i], xyz[1][i], xyz[2][i]);
    const auto& f = body[fi];
    std::vector<long long> corners;
    for (std::size_t k = 0; k + 1 < f.list_start.size(); ++k) {
        corners.clear();
        const std::string at = path + ": face " + std::to_string(k) + ": ";
        for (std::uint64_t c = f.list_start[k]; c < f.list_start[k + 1]; ++c) {
            const double v = f.list_items[c];
            if (!(v >= 0) || v != std::floor(v) || v > 4294967295.0)
                throw Error(at + "the vertex index " + std::to_string(v) + " is not a whole number in range");
            corners.push_back(static_cast<long long>(v));
        }
        add_polygon(mesh, corners, at);
    }
    return mesh;
}

}  // namespace uos::detail
