/// @file simplify_sphericity.h
/// @brief Sphericity clustering of a sphere set (thesis 4.2.2).
#pragma once
#include <cstdint>
#include <vector>

#include "uos/core/progress.h"
#include "uos/core/sphere_set.h"

namespace uos {

/// @brief The clusters and what they guarantee.
struct ClusterResult {
    SphereSet spheres;                   ///< one enclosing sphere per cluster, largest first
    std::vector<std::uint32_t> cluster;  ///< for each input sphere, the cluster holding it
    double sigma = 1.0;                  ///< the sphericity every cluster reaches
    /// Observation 3: the clustering adds at most 2 r_L (1 - sigma) / sigma to the error,
    /// r_L the largest input radius.
    double added_error_bound = 0.0;
};

/// @brief Cluster spheres by sphericity, largest first: a is the largest unclustered
/// sphere; the candidates are the unclustered spheres wholly inside the sphere concentric
/// with a of radius r_a (2 / sigma - 1); c is their smallest enclosing sphere (CGAL's
/// Min_sphere_of_spheres_d); while r_a / r_c < sigma the support sphere (other than a)
/// whose removal raises the sphericity most is dropped. Every input sphere lies inside
/// its cluster's sphere, so the result's union contains the input's. Spheres sharing a
/// centre (duplicates, concentric ones) are first merged into the largest of them
/// (merge_concentric) and join its cluster.
/// @param spheres the input (radii > 0).
/// @param sigma the sphericity, in (0, 1]; 1 keeps every sphere (up to duplicates).
/// @param progress reports "cluster".
/// @throws uos::Error when sigma is outside (0, 1].
ClusterResult cluster_by_sphericity(const SphereSet& spheres, double sigma, const Progress& progress = {});

/// @brief Cluster by an absolute tolerance (thesis 4.2.4): the sphericity of the cluster
/// started by a sphere of radius r_a is 2 r_a / (2 r_a + tolerance), so that no cluster
/// sphere reaches farther than @p tolerance beyond the input's union (Observation 3).
/// ClusterResult::sigma is the smallest sphericity used, added_error_bound the tolerance.
/// @throws uos::Error when the tolerance is negative or not finite.
ClusterResult cluster_by_tolerance(const SphereSet& spheres, double tolerance, const Progress& progress = {});


}  // namespace uos
