/// @file mesh_topology.h
/// @brief What kind of solid a triangle soup is: closed or not, parts, orientation.
#pragma once
#include <string>
#include <vector>

#include "uos/core/triangle_mesh.h"

namespace uos {

/// @brief Facts about a soup, found with CGAL's polygon-mesh processing.
struct MeshTopology {
    bool is_polygon_mesh = false;  ///< the soup could be made a combinatorial manifold mesh
    bool closed = false;           ///< no border edges
    std::size_t components = 0;    ///< connected parts
    std::size_t border_edges = 0;
};

/// @brief Inspect @p mesh. Never throws on bad topology; reports it instead.
MeshTopology mesh_topology(const TriangleMesh& mesh);

/// @brief Points with the direction each is seen from (for meshes: outward normals).
struct OrientedPoints {
    std::vector<Vec3> points;
    std::vector<Vec3> directions;
    bool closed = false;  ///< the mesh had no border, so the normals bound a volume
};

/// @brief The mesh vertices with unit vertex normals (CGAL's compute_vertex_normals), the
/// mesh oriented with CGAL so that it bounds a volume when it is closed. Vertices that no
/// triangle uses are dropped; CGAL may duplicate non-manifold vertices.
OrientedPoints outward_vertex_normals(const TriangleMesh& mesh);

/// @brief Throws uos::Error naming @p what and why when @p mesh is not closed (it then bounds
/// no definite solid): its number of border edges, or that no face has three distinct corners.
void require_closed_mesh(const TriangleMesh& mesh, const std::string& what);

}  // namespace uos
