/// @file simplify.h
/// @brief Simplify a sphere set (thesis ch. 4): sphericity clustering by a sphericity, an
/// absolute tolerance or a target count, then removal of redundant spheres.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "uos/core/progress.h"
#include "uos/core/sphere_set.h"

namespace uos {

/// @brief How the amount of simplification is asked for.
enum class SimplifyMode {
    Sphericity,  ///< value = sigma in (0, 1]
    Tolerance,   ///< value = absolute tolerance in world units (thesis 4.2.4)
    Count,       ///< value = target sphere count
};

/// @brief What to simplify by.
struct SimplifyOptions {
    SimplifyMode mode = SimplifyMode::Sphericity;
    double value = 0.95;
    bool remove_redundant = true;  ///< thesis 4.2.3: drop spheres that add no volume
};

/// @brief The simplified set and what it guarantees: its union contains the input's and
/// reaches at most error_bound beyond it.
struct SimplifyResult {
    SphereSet spheres;
    std::vector<std::uint32_t> cluster;  ///< for each input sphere, its cluster of the clustering step
                                         ///< (before redundant removal and count mode's pair merges)
    std::size_t cluster_count = 0;       ///< clusters of the clustering step
    double sigma = 1.0;                  ///< the sphericity every cluster of the clustering step reaches
                                         ///< (count mode's pair merges may go below it; error_bound covers them)
    double error_bound = 0.0;            ///< Observation 3: added error <= this
    std::size_t redundant_removed = 0;
};

/// @brief Simplify @p spheres as @p options asks. Count mode searches the sphericity
/// (the count is monotone in it, thesis 4.2.4) until the count after redundant removal is
/// within 1% of the target; when that still leaves more spheres than asked for (up to 4000
/// spheres), the pairs whose enclosing sphere grows least are merged until the count is
/// exact, and when every sphericity jumps over the 1% band (many clusters merging at once)
/// the merging starts from the fewest counts above the target. Merging keeps the containment and adds twice the largest growth to error_bound.
/// Inputs of over 20,000 spheres are first clustered at sphericity 0.98 and the count is
/// searched on those clusters (fast; the error bounds of both stages add up, and sigma is
/// the second stage's, relative to the first stage's clusters).
/// @param progress reports "cluster" (count mode: once per trial) and "redundant".
/// @throws uos::Error for a value out of range (sigma outside (0, 1], negative tolerance,
/// count < 1 or above what the input reduces to at sigma = 1), or bad spheres.
SimplifyResult simplify_spheres(const SphereSet& spheres, const SimplifyOptions& options,
                                const Progress& progress = {});

}  // namespace uos
