/// @file registration.h
/// @brief Register one sphere model onto another from their matched spheres (thesis 6.4.1).
#pragma once
#include <Eigen/Core>

#include "uos/core/progress.h"
#include "uos/match/sphere_matching.h"
#include "uos/match/internal/transform_fit.h"

namespace uos {

/// @brief The matching registration uses by default: led by position (the thesis's 3D
/// registration example used wf = 0), so that matched centres are close once aligned.
inline MatchOptions registration_match_options() {
    MatchOptions o;
    o.weights = {1.0, 0.0, 0.0};
    return o;
}

/// @brief What to fit and how long to iterate.
struct RegistrationOptions {
    TransformKind kind = TransformKind::Similarity;
    MatchOptions match = registration_match_options();  ///< weights, the initial alignment and parts
    int max_iterations = 20;       ///< rounds of match + fit (0: the alignment's similarity only)
    double tolerance = 1e-6;       ///< stop when T changes less than this (relative to B's diameter)
    /// Each fit uses this fraction of the optimal pairs, the closest under the current T
    /// (trimmed least squares): two samplings of one shape always leave some pairs far
    /// apart, and those would pull the fit off.
    double trim = 0.5;
};

/// @brief The transform and how well it fits.
struct Registration {
    Eigen::Matrix4d transform = Eigen::Matrix4d::Identity();  ///< maps A onto B (column vectors)
    SphereMatch match;             ///< the last matching (A mapped by transform, B's frame)
    int iterations = 0;            ///< fits done
    double rms = 0.0;              ///< RMS distance of the closest `trim` of the final matched centres
    bool converged = false;        ///< the last fit moved T less than the tolerance (a settled
                                   ///< local fit: it does not prove the alignment was right)
};

/// @brief Find T with T(A) close to B: start from the alignment's similarity (thesis
/// 6.3.1), then repeat { match T(A) against B in B's normalised frame; fit T of @p kind by
/// least squares to the closest @c trim of the optimal pairs' centres (radii too for a
/// similarity's scale) } until T moves less than the tolerance.
/// @throws uos::Error for empty or bad sets or options out of range.
Registration register_spheres(const SphereSet& a, const SphereSet& b,
                              const RegistrationOptions& options = {}, const Progress& progress = {});

}  // namespace uos
