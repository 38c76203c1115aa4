/// @file union_measures.h
/// @brief Mass properties of a union of spheres: volume, surface area, centre of mass and
/// inertia tensor (thesis 2.2.3).
#pragma once
#include <Eigen/Core>

#include "uos/core/progress.h"
#include "uos/core/sphere_set.h"

namespace uos {

/// @brief Volume, area and moments of the union (unit density).
struct UnionMeasures {
    double volume = 0.0;
    double area = 0.0;                                      ///< area of the union's boundary
    Vec3 centroid = Vec3::Zero();                           ///< centre of mass
    Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();      ///< about the centroid: integral of (|x|^2 I - x x^T) dV
    /// Stated bound on the relative error of volume and area (and of the centroid's offset
    /// and the inertia relative to the set's size): the method is exact up to rounding, so
    /// this is 1e-8 whatever accuracy was asked for (the centres are first
    /// jittered by 1e-9 of their radius, which puts degenerate sets in general position).
    double relative_accuracy = 0.0;
};

/// @brief Measure the union of @p spheres, exactly up to rounding: the divergence theorem
/// reduces every quantity to integrals over the exposed part of each sphere, which Stokes'
/// theorem on the sphere turns into closed-form integrals along the circle arcs bounding it
/// (no sampling). Balls inside another contribute nothing; of identical balls one counts.
/// An empty set gives all zeros.
/// @param spheres the spheres (radii > 0, finite).
/// @param relative_accuracy the wanted relative accuracy of volume and area (e.g. 1e-4),
///        > 0; the result states the bound it reached (1e-8: exact up to a 1e-9 jitter of the centres).
/// @param progress reports "measure".
/// @throws uos::Error for a non-positive radius, a non-finite value or a non-positive accuracy.
UnionMeasures measure_union(const SphereSet& spheres, double relative_accuracy = 1e-4,
                            const Progress& progress = {});

}  // namespace uos
