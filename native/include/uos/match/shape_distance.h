/// @file shape_distance.h
/// @brief The normalised shape distance between models and a distance matrix (thesis 6.4.2).
#pragma once
#include <Eigen/Core>
#include <vector>

#include "uos/core/progress.h"
#include "uos/match/sphere_matching.h"

namespace uos {

/// @brief Mean normalised sphere distance of the matching of @p a and @p b (in [0, 3];
/// 0 for identical models). Symmetric in a and b.
double shape_distance(const SphereSet& a, const SphereSet& b, const MatchOptions& options = {},
                      const Progress& progress = {});

/// @brief Shape distances between every pair of @p models (symmetric, zero diagonal).
/// Each model is prepared once; pairs run in parallel.
/// @param progress reports "distance matrix".
Eigen::MatrixXd distance_matrix(const std::vector<SphereSet>& models, const MatchOptions& options = {},
                                const Progress& progress = {});

}  // namespace uos
