#include "uos/core/triangle_mesh.h"

#include <cmath>
#include <limits>

#include "uos/core/error.h"

namespace uos {

void validate_mesh(const TriangleMesh& mesh, const std::string& what) {
    if (mesh.vertices.empty() || mesh.triangles.empty())
        throw Error(what + ": the mesh is empty (" + std::to_string(mesh.vertices.size()) +
                    " vertices, " + std::to_string(mesh.triangles.size()) + " triangles)");
    for (std::size_t i = 0; i < mesh.vertices.size(); ++i)
        if (!mesh.vertices[i].allFinite())
            throw Error(what + ": vertex " + std::to_string(i) + " has a NaN or infinite coordinate");
        else if (mesh.vertices[i].cwiseAbs().maxCoeff() > 1e30)
            // Lengths are squared on the way (areas, distances): beyond 1e150 they overflow, and
            // no model is measured in units that small.
            throw Error(what + ": vertex " + std::to_string(i) + " has a coordinate beyond 1e30 in magnitude");
    const auto n = mesh.vertices.size();
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
        for (auto v : mesh.triangles[t])
            if (v >= n)
                throw Error(what + ": triangle " + std::to_string(t) + " uses vertex " +
                            std::to_string(v) + " but there are only " + std::to_string(n));
}

void require_area(const TriangleMesh& mesh, const std::string& what) {
    Vec3 lo, hi;
    mesh_bounds(mesh, lo, hi);
    const double longest = (hi - lo).maxCoeff();
    if (!(longest > 0)) throw Error(what + ": the mesh has no size: all its vertices are at one point");
    if (!(mesh_area(mesh) > 1e-12 * longest * longest))
        throw Error(what + ": the mesh has no area: every triangle is degenerate (corners collinear or repeated)");
}

void mesh_bounds(const TriangleMesh& mesh, Vec3& lo, Vec3& hi) {
    lo = Vec3::Constant(std::numeric_limits<double>::infinity());
    hi = -lo;
    for (const auto& t : mesh.triangles)
        for (auto v : t) {
            lo = lo.cwiseMin(mesh.vertices[v]);
            hi = hi.cwiseMax(mesh.vertices[v]);
        }
}

double mesh_area(const TriangleMesh& mesh) {
    double a = 0;
    for (const auto& t : mesh.triangles) {
        const Vec3& p = mesh.vertices[t[0]];
        a += 0.5 * (mesh.vertices[t[1]] - p).cross(mesh.vertices[t[2]] - p).norm();
    }
    return a;
}

}  // namespace uos
