#include "uos/convert/internal/mesh_orientation.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/repair_polygon_soup.h>

#include <numeric>

#include "uos/core/error.h"

namespace uos {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
namespace PMP = CGAL::Polygon_mesh_processing;

std::size_t find(std::vector<std::size_t>& parent, std::size_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
}

double tetra_volume(const Vec3& o, const Vec3& a, const Vec3& b, const Vec3& c) {
    return (a - o).dot((b - o).cross(c - o)) / 6.0;
}

}  // namespace

double signed_volume(const TriangleMesh& mesh) {
    Vec3 o = Vec3::Zero();
    for (const auto& v : mesh.vertices) o += v;
    if (!mesh.vertices.empty()) o /= double(mesh.vertices.size());
    double v = 0;
    for (const auto& t : mesh.triangles)
        v += tetra_volume(o, mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]]);
    return v;
}

OrientedMesh orient_outward(const TriangleMesh& in) {
    std::vector<K::Point_3> points;
    points.reserve(in.vertices.size());
    for (const auto& v : in.vertices) points.emplace_back(v.x(), v.y(), v.z());
    std::vector<std::array<std::size_t, 3>> polygons;
    std::vector<Vec3> input_normals;  // to count the faces turned
    polygons.reserve(in.triangles.size());
    for (const auto& t : in.triangles)
        if (t[0] != t[1] && t[1] != t[2] && t[0] != t[2]) {
            polygons.push_back({t[0], t[1], t[2]});
            const Vec3 &a = in.vertices[t[0]], &b = in.vertices[t[1]], &c = in.vertices[t[2]];
            input_normals.push_back((b - a).cross(c - a));
        }
    if (polygons.empty()) throw Error("no triangle has three distinct vertices");
    PMP::merge_duplicate_points_in_polygon_soup(points, polygons);
    PMP::orient_polygon_soup(points, polygons);

    OrientedMesh out;
    out.mesh.vertices.reserve(points.size());
    for (const auto& p : points) out.mesh.vertices.emplace_back(p.x(), p.y(), p.z());
    const auto& V = out.mesh.vertices;

    // Parts: triangles joined through shared (welded, manifold) vertices.
    std::vector<std::size_t> parent(V.size());
    std::iota(parent.begin(), parent.end(), std::size_t(0));
    for (const auto& p : polygons) {
        parent[find(parent, p[1])] = find(parent, p[0]);
        parent[find(parent, p[2])] = find(parent, p[0]);
    }
    std::vector<std::size_t> part_of_root(V.size(), std::size_t(-1));
    std::vector<std::size_t> part(polygons.size());
    for (std::size_t f = 0; f < polygons.size(); ++f) {
        const std::size_t r = find(parent, polygons[f][0]);
        if (part_of_root[r] == std::size_t(-1)) part_of_root[r] = out.parts++;
        part[f] = part_of_root[r];
    }
    // Signed volume per part, about the part's own centroid (so a part with small holes
    // still measures its own inside).
    std::vector<Vec3> centroid(out.parts, Vec3::Zero());
    std::vector<double> weight(out.parts, 0.0), volume(out.parts, 0.0);
    for (std::size_t f = 0; f < polygons.size(); ++f) {
        centroid[part[f]] += V[polygons[f][0]] + V[polygons[f][1]] + V[polygons[f][2]];
        weight[part[f]] += 3;
    }
    for (std::size_t k = 0; k < out.parts; ++k) centroid[k] /= weight[k];
    for (std::size_t f = 0; f < polygons.size(); ++f)
        volume[part[f]] += tetra_volume(centroid[part[f]], V[polygons[f][0]], V[polygons[f][1]], V[polygons[f][2]]);
    std::vector<std::uint8_t> flip(out.parts, 0);
    for (std::size_t k = 0; k < out.parts; ++k)
        if (volume[k] < 0) {
            flip[k] = 1;
            ++out.flipped_parts;
        }
    out.mesh.triangles.reserve(polygons.size());
    for (std::size_t f = 0; f < polygons.size(); ++f) {
        auto p = polygons[f];
        if (flip[part[f]]) std::swap(p[1], p[2]);
        out.mesh.triangles.push_back({std::uint32_t(p[0]), std::uint32_t(p[1]), std::uint32_t(p[2])});
        const Vec3 n = (V[p[1]] - V[p[0]]).cross(V[p[2]] - V[p[0]]);
        if (polygons.size() == input_normals.size() && n.dot(input_normals[f]) < 0) ++out.flipped_faces;
    }
    // Inside out: the input's own signed volume is negative and most of what it encloses.
    double enclosed = 0;
    for (double v : volume) enclosed += std::abs(v);
    const double input_volume = signed_volume(in);
    out.inside_out = enclosed > 0 && input_volume < -0.5 * enclosed;
    return out;
}

}  // namespace uos
