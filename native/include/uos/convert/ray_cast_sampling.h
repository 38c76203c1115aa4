/// @file ray_cast_sampling.h
/// @brief Boundary points of any triangle model by ray casting it from several directions
/// (thesis 3.4), with CGAL's AABB tree.
#pragma once
#include <vector>

#include "uos/core/progress.h"
#include "uos/core/range_scan.h"
#include "uos/core/triangle_mesh.h"

namespace uos {

/// @brief How a model is ray-cast.
struct RayCastOptions {
    int views = 14;          ///< number of view directions (see view_directions)
    double spacing = 0.0;    ///< distance between parallel rays; 0 = from @c resolution
    int resolution = 128;    ///< rays along the longest bounding-box side, when spacing is 0
    double memory_limit_gb = 8.0;  ///< refuse ray counts estimated to need more than this
    /// Surfaces seen from both sides (sheets, walls of open meshes seen through their holes)
    /// enclose nothing; their points move this much apart so that they become shells this
    /// thick. 0 = 2 x the ray spacing; negative = leave them (they then vanish).
    double shell_thickness = 0.0;
};

/// @brief @p count unit directions spread over the sphere: for 6, 14 and 26 the face,
/// face + corner and face + corner + edge directions of a cube (so axis-aligned faces are
/// seen head-on); for any other count a spherical Fibonacci lattice. Deterministic.
/// @throws uos::Error when @p count is below 2 or above 1000.
std::vector<Vec3> view_directions(int count);

/// @brief The ray spacing @p options gives for @p mesh.
/// @throws uos::Error for a resolution below 2, a non-positive spacing or a flat mesh.
double ray_spacing(const TriangleMesh& mesh, const RayCastOptions& options);

/// @brief Move apart the points of @p scan that lie on a surface seen from both sides: a
/// point moves @p thickness / 2 towards its viewer when another point within 1.5 x
/// @p spacing lies on the same surface (its own surface normal within 45 degrees of the
/// point's, up to sign, and within half a spacing of the point's tangent plane) but was
/// seen from the other side of it. Uses only the normals' lines, never their orientation,
/// so soups and inconsistently wound meshes work. Solids thicker than half a spacing keep
/// their points where they are.
/// @param surface_normals per point, the unit normal of the surface it lies on (any sign).
/// @returns the number of points moved.
std::size_t thicken_two_sided(RangeScan& scan, const std::vector<Vec3>& surface_normals, double thickness,
                              double spacing);

/// @brief Cast parallel rays at @c spacing from each view direction over the whole model and
/// keep the first hit of each ray: a point seen from that view (thesis 3.4). The mesh may be
/// open, self-intersecting, a soup, several parts or inconsistently oriented: only first
/// hits are used, never face orientation. The lattice of each view is shifted by a
/// different fraction of the spacing, so opposite views do not sample the same points.
/// @param mesh world-space triangles (validated).
/// @param progress reports "ray casting".
/// Points on surfaces seen from both sides are then moved apart (thicken_two_sided).
/// @returns a scan with one orthographic view per direction and @c spacing set.
/// @throws uos::Error for an invalid mesh or options (fewer than 2 or more than 1000 views, a
/// non-finite shell thickness, a ray count over the memory limit), or when no ray hits the model.
RangeScan ray_cast_mesh(const TriangleMesh& mesh, const RayCastOptions& options,
                        const Progress& progress = {});

}  // namespace uos
