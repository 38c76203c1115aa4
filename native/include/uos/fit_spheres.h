/// @file fit_spheres.h
/// @brief Budget fit (beyond the thesis): choose and refine a given number of spheres that
/// keep the two-sided Hausdorff and mean distance to a mesh surface small.
#pragma once
#include <cstddef>

#include "uos/progress.h"
#include "uos/sphere_set.h"
#include "uos/surface_distance.h"
#include "uos/triangle_mesh.h"

namespace uos {

/// @brief What to fit.
struct FitOptions {
    std::size_t count = 64;      ///< the number of spheres wanted
    bool conservative = false;   ///< the union must contain the mesh's solid (see fit_spheres)
    std::size_t surface_samples = 0;  ///< samples of the mesh surface; 0 = from the count
    int refine_iterations = 40;  ///< rounds of local refinement of centres and radii
    bool measure = true;         ///< fill FitResult::distance (costs about as much as the refinement)
};

/// @brief The fitted spheres and the numbers behind them.
struct FitResult {
    SphereSet spheres;
    double cover_distance = 0.0;  ///< every surface sample lies within this of an inscribed ball chosen
    double offset = 0.0;          ///< the amount the inscribed balls were grown by before refinement
    double sample_spacing = 0.0;  ///< about the distance between neighbouring surface samples
    /// The result measured against the mesh (union_mesh_distance at 1/500 of the mesh's
    /// bounding-box diagonal), when FitOptions::measure.
    SurfaceDistance distance;
};

/// @brief Fit @p options.count spheres to the closed @p mesh.
///
/// 1. Candidates: the balls centred at the centres of @p candidates (the mesh's dense
///    spheres, which lie on its medial axis) with the radius of the largest ball inside the
///    mesh there (the exact distance to the surface, CGAL AABB tree).
/// 2. Selection: for a cover distance d, a greedy set cover of the surface samples, a
///    sample counting as covered by a ball it is within d of; d is bisected to the smallest
///    one whose cover needs at most count balls, and the remaining budget goes greedily to
///    the samples not covered at the next smaller d.
/// 3. The balls are grown by half the largest sample distance, which balances the outward
///    and inward error; then centres and radii are refined to lower the largest two-sided
///    distance at the samples (mesh samples to the union, union surface samples to the mesh).
/// Conservative: after the refinement each sample goes to the ball that reaches it with the
/// least growth, each ball grows just enough to hold its samples plus the sample spacing,
/// then shrinks back as far as the samples only it holds allow: the union contains every
/// surface sample with that margin and, through them, the mesh's solid up to gaps narrower
/// than the sample spacing (tested with independent dense samples and interior points).
/// @param candidates centres inside the mesh (e.g. convert_mesh's spheres; their radii are not used).
/// @param progress reports "fit: select" and "fit: refine".
/// @throws uos::Error for an invalid or open mesh, count 0, no candidate inside the mesh, or fewer
/// candidates than count.
FitResult fit_spheres(const TriangleMesh& mesh, const SphereSet& candidates, const FitOptions& options,
                      const Progress& progress = {});

}  // namespace uos
