/// @file fit_spheres.h
/// @brief Budget fit (beyond the thesis): choose and refine a given number of spheres that
/// keep the two-sided Hausdorff and mean distance to a mesh surface small.
#pragma once
#include <cstddef>

#include "uos/core/progress.h"
#include "uos/core/sphere_set.h"
#include "uos/measure/surface_distance.h"
#include "uos/core/triangle_mesh.h"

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
    /// A bound on how far any point of the mesh's solid lies outside the union (model units):
    /// 0 when a conservative fit's cover is certified (see fit_spheres); otherwise the largest
    /// distance of a surface sample outside the union.
    double worst_gap = 0.0;
    /// How far the union reaches outside the solid: the largest distance from a sample of the
    /// union's surface to the mesh, where it lies outside (model units). The samples lie 1.5 x
    /// sample_spacing apart (conservative: at most 1/500 of the diagonal), but number at most
    /// 150,000: a union far larger than the mesh is sampled coarser.
    double worst_protrusion = 0.0;
    bool cover_certified = false;  ///< the conservative fit's cover of the solid is proven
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
/// Conservative: the refined balls then grow to cover the surface: each grows just enough to
/// hold, with a slack of 1/1000 of the diagonal, the points of a lattice on every triangle
/// (sub-triangle edges at most 1.5 x the slack, so every surface point is within the slack of
/// one) that it reaches with the least growth, then shrinks back as far as the points only it
/// holds allow: the union holds the surface. Then no vertex of the spheres' power diagram
/// that the union misses may lie inside the mesh (a hole of the union inside the solid would
/// hold one); a found one grows the four spheres of its cell to hold it (up to 16 rounds), and
/// with none left the union holds the solid: FitResult::cover_certified. (A local search
/// alternating least-squares moves with this cover step did not reach less far outside the
/// mesh on CGAL's hand and bunny, so there is none.) The side tests come from the mesh's
/// closest faces.
/// @param candidates centres inside the mesh (e.g. convert_mesh's spheres; their radii are not used).
/// @param progress reports "fit: select", "fit: refine" and, when conservative, "fit: conservative".
/// @throws uos::Error for an invalid or open mesh, count 0, no candidate inside the mesh, or fewer
/// candidates than count.
FitResult fit_spheres(const TriangleMesh& mesh, const SphereSet& candidates, const FitOptions& options,
                      const Progress& progress = {});

}  // namespace uos
