/// @file registration.h
/// @brief Register one sphere model onto another from their matched spheres (thesis 6.4.1).
#pragma once
#include <Eigen/Core>

#include "uos/progress.h"
#include "uos/sphere_matching.h"
#include "uos/transform_fit.h"

namespace uos {

/// @brief What to fit and how long to iterate.
struct RegistrationOptions {
    TransformKind kind = TransformKind::Similarity;
    MatchOptions match;            ///< weights, the initial alignment and parts
    int max_iterations = 10;       ///< rounds of match + fit after the first
    double tolerance = 1e-6;       ///< stop when T changes less than this (relative to B's diameter)
};

/// @brief The transform and how well it fits.
struct Registration {
    Eigen::Matrix4d transform = Eigen::Matrix4d::Identity();  ///< maps A onto B (column vectors)
    SphereMatch match;             ///< the last matching (A mapped by transform, B's frame)
    int iterations = 0;            ///< fits done
    double rms = 0.0;              ///< weighted RMS distance of the matched centres after the fit
    bool converged = false;
};

/// @brief Find T with T(A) close to B: start from the alignment's similarity, then
/// repeat { match T(A) against B in B's normalised frame; fit T of @p kind to the optimal
/// pairs' centres (and radii for a similarity) by least squares } until T settles.
/// @throws uos::Error for empty or bad sets.
Registration register_spheres(const SphereSet& a, const SphereSet& b,
                              const RegistrationOptions& options = {}, const Progress& progress = {});

}  // namespace uos
