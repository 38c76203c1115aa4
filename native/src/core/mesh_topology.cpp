#include "uos/core/mesh_topology.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/compute_normal.h>
#include <CGAL/Polygon_mesh_processing/connected_components.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/helpers.h>

#include <algorithm>

#include "uos/core/error.h"

namespace uos {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = K::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;
namespace PMP = CGAL::Polygon_mesh_processing;

/// The soup as a CGAL surface mesh, each part consistently oriented (non-manifold
/// vertices are duplicated by CGAL). Faces that repeat a vertex and vertices no face uses are
/// left out (CGAL's orientation crashes on isolated vertices). Returns false when CGAL cannot
/// make a mesh of it, or no face is left.
bool soup_to_mesh(const TriangleMesh& in, Mesh& mesh) {
    std::vector<std::size_t> index(in.vertices.size(), std::size_t(-1));  // in -> points
    std::vector<Point> points;
    std::vector<std::array<std::size_t, 3>> polygons;
    polygons.reserve(in.triangles.size());
    for (const auto& t : in.triangles) {
        if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) continue;
        std::array<std::size_t, 3> f;
        for (int j = 0; j < 3; ++j) {
            auto& k = index[t[j]];
            if (k == std::size_t(-1)) {
                k = points.size();
                const Vec3& v = in.vertices[t[j]];
                points.emplace_back(v.x(), v.y(), v.z());
            }
            f[j] = k;
        }
        polygons.push_back(f);
    }
    if (polygons.empty()) return false;
    // Orienting a soup is costly; most inputs are already polygon meshes.
    if (!PMP::is_polygon_soup_a_polygon_mesh(polygons)) {
        PMP::orient_polygon_soup(points, polygons);
        if (!PMP::is_polygon_soup_a_polygon_mesh(polygons)) return false;
    }
    PMP::polygon_soup_to_polygon_mesh(points, polygons, mesh);
    return !mesh.is_empty();
}

}  // namespace

MeshTopology mesh_topology(const TriangleMesh& in) {
    MeshTopology t;
    Mesh mesh;
    if (!soup_to_mesh(in, mesh)) return t;
    t.is_polygon_mesh = true;
    for (auto h : mesh.halfedges())
        if (mesh.is_border(h)) ++t.border_edges;
    t.closed = t.border_edges == 0;
    auto fcc = mesh.add_property_map<Mesh::Face_index, std::size_t>("f:cc").first;
    t.components = PMP::connected_components(mesh, fcc);
    return t;
}

OrientedPoints outward_vertex_normals(const TriangleMesh& in) {
    OrientedPoints out;
    Mesh mesh;
    if (!soup_to_mesh(in, mesh)) return out;
    out.closed = CGAL::is_closed(mesh);
    if (out.closed) PMP::orient_to_bound_a_volume(mesh);
    auto vnormals = mesh.add_property_map<Mesh::Vertex_index, K::Vector_3>("v:normals", CGAL::NULL_VECTOR).first;
    PMP::compute_vertex_normals(mesh, vnormals);
    out.points.reserve(mesh.number_of_vertices());
    out.directions.reserve(mesh.number_of_vertices());
    for (auto v : mesh.vertices()) {
        const auto& p = mesh.point(v);
        const auto& n = vnormals[v];
        out.points.emplace_back(p.x(), p.y(), p.z());
        out.directions.emplace_back(n.x(), n.y(), n.z());
    }
    return out;
}

void require_closed_mesh(const TriangleMesh& mesh, const std::string& what) {
    const MeshTopology topo = mesh_topology(mesh);
    if (!topo.is_polygon_mesh) {
        const bool any_face = std::any_of(mesh.triangles.begin(), mesh.triangles.end(), [&](const auto& t) {
            const Vec3 &a = mesh.vertices[t[0]], &b = mesh.vertices[t[1]], &c = mesh.vertices[t[2]];
            return a != b && b != c && a != c;
        });
        throw Error(what + (any_face ? ": the mesh is not a surface CGAL can orient, so it bounds no definite solid"
                                     : ": the mesh has no face with three distinct corners, so it bounds no solid"));
    }
    if (!topo.closed)
        throw Error(what + ": the mesh is not closed (" + std::to_string(topo.border_edges) +
                    " border edges), so it bounds no definite solid");
}

}  // namespace uos
