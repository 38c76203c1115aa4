/// @file radius_histogram.h
/// @brief Histogram of sphere radii (thesis fig. 3.14-3.15: show large spheres first).
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace uos {

/// @brief Equal-width bins over [min radius, max radius].
struct RadiusHistogram {
    std::vector<double> edges;         ///< bins + 1 bin edges, ascending
    std::vector<std::uint64_t> counts; ///< spheres per bin; the last bin includes its upper edge
};

/// @brief The most bins radius_histogram makes (a histogram, not an allocation of any size).
constexpr int kMaxHistogramBins = 1000000;

/// @brief Histogram of @p radii in @p bins equal-width bins (1 <= bins <= kMaxHistogramBins).
/// @param radii the radii; an empty input gives an empty histogram.
/// @param bins the number of bins.
RadiusHistogram radius_histogram(const Eigen::VectorXd& radii, int bins = 32);

}  // namespace uos
