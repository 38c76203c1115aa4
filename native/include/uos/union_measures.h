/// @file union_measures.h
/// @brief Mass properties of a union of spheres: volume, surface area, centre of mass and
/// inertia tensor (thesis 2.2.3).
#pragma once
#include <Eigen/Core>

#include "uos/progress.h"
#include "uos/sphere_set.h"

namespace uos {

/// @brief Volume, area and moments of the union (unit density).
struct UnionMeasures {
    double volume = 0.0;
    double area = 0.0;                                      ///< area of the union's boundary
    Vec3 centroid = Vec3::Zero();                           ///< centre of mass
    Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();      ///< about the centroid: integral of (|x|^2 I - x x^T) dV
    double relative_accuracy = 0.0;                         ///< stated bound on the relative error of volume and area
};

/// @brief Measure the union of @p spheres.
/// @param spheres the spheres (radii > 0, finite).
/// @param relative_accuracy the wanted relative accuracy of volume and area (e.g. 1e-4);
///        the result states the bound it reached.
/// @param progress reports "measure".
/// @throws uos::Error for a non-positive radius or a non-finite value.
UnionMeasures measure_union(const SphereSet& spheres, double relative_accuracy = 1e-4,
                            const Progress& progress = {});

}  // namespace uos
