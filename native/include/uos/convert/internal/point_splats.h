/// @file point_splats.h
/// @brief Oriented points as a triangle soup whose generalized winding number is theirs:
/// each point becomes a small square "splat" of the surface area it stands for (Barill,
/// Dickson, Schmidt, Levin, Jacobson 2018, section 5: w of a point cloud is the sum of
/// a_i n_i . (p_i - q) / (4 pi |p_i - q|^3), the far field of such splats).
#pragma once
#include <string>
#include <vector>

#include "uos/core/range_scan.h"
#include "uos/core/triangle_mesh.h"

namespace uos {

/// @brief The surface area each point stands for, world units squared: pi d_k^2 / k, with
/// d_k the distance to its k-th nearest distinct point (a disc of radius d_k holds about
/// k points of a uniform sample). Copies of a point share its area (the first copy has it,
/// the others 0). Barill et al. take the Voronoi area in the tangent plane instead; only
/// the sign of w - 1/2 is used here, and it stays right for areas off by a factor of 2.
/// @throws uos::Error for fewer than 2 distinct points or k < 1.
std::vector<double> point_areas(const std::vector<Vec3>& points, int k = 8);

/// @brief Outward unit normals for the points of @p scan: a point with only a direction
/// (view -1) keeps it as its normal; a point seen from a view gets a normal fitted to its
/// @p k nearest neighbours (CGAL jet_estimate_normals), turned to face its viewer.
/// @returns the normals; @p estimated receives how many were fitted.
std::vector<Vec3> outward_normals(const RangeScan& scan, std::size_t* estimated = nullptr, int k = 18);

/// @brief One square splat per point (two triangles), centred on it, normal to its normal
/// (the triangles' right-handed normal), of area @p areas[i]; points of zero area get none.
TriangleMesh oriented_point_splats(const std::vector<Vec3>& points, const std::vector<Vec3>& normals,
                                   const std::vector<double>& areas);

/// @brief (1/3) sum a_i (p_i - c) . n_i: the volume the oriented points enclose by the
/// divergence theorem (c their centroid); negative when the normals point inwards.
double oriented_points_volume(const std::vector<Vec3>& points, const std::vector<Vec3>& normals,
                              const std::vector<double>& areas);

}  // namespace uos
