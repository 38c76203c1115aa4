/// @file triangle_mesh.h
/// @brief A triangle soup in world space: the mesh input of every route.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "uos/core/sphere_set.h"

namespace uos {

/// @brief Vertices and triangles (indices into vertices). No manifoldness is assumed.
struct TriangleMesh {
    std::vector<Vec3> vertices;
    std::vector<std::array<std::uint32_t, 3>> triangles;
};

/// @brief Throws uos::Error when the mesh has no triangles, a non-finite coordinate or
/// an index out of range. @p what names the mesh in the message (a file or object name).
void validate_mesh(const TriangleMesh& mesh, const std::string& what);

/// @brief Throws uos::Error (starting with @p what) when the mesh has no area: all its
/// vertices at one point, or every triangle degenerate (corners collinear or repeated, up to
/// rounding: a total area below 1e-12 of its bounding box's longest side squared).
void require_area(const TriangleMesh& mesh, const std::string& what);

/// @brief Axis-aligned bounds of the vertices that triangles use.
void mesh_bounds(const TriangleMesh& mesh, Vec3& lo, Vec3& hi);

/// @brief Total triangle area.
double mesh_area(const TriangleMesh& mesh);

}  // namespace uos
