/// @file delaunay_spheres.h
/// @brief Circumspheres of the Delaunay tetrahedralization of points (thesis 3.1 steps 2-3).
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "uos/core/progress.h"
#include "uos/core/sphere_set.h"

namespace uos {

/// @brief The circumsphere of one finite Delaunay tetrahedron and its four vertices.
struct DelaunaySphere {
    Vec3 center;
    double radius;
    std::array<std::uint32_t, 4> vertices;  ///< indices into the input points, ascending
};

/// @brief Indices (ascending) of the distinct points: the smallest index of each group of
/// equal points. The others never appear as Delaunay vertices.
std::vector<std::uint32_t> distinct_point_indices(const std::vector<Vec3>& points);

/// @brief Delaunay-tetrahedralize @p points with CGAL (in parallel with TBB) and return the
/// circumsphere of every finite tetrahedron, ordered by vertex indices (deterministic).
/// Duplicate points are merged (the smallest index wins).
/// @param points at least 4 points, not all coplanar.
/// @param progress reports "delaunay" and "circumspheres".
/// @throws uos::Error when there are fewer than 4 distinct points or all are coplanar.
std::vector<DelaunaySphere> delaunay_spheres(const std::vector<Vec3>& points,
                                             const Progress& progress = {});

}  // namespace uos
