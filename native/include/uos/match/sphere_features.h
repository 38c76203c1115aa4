/// @file sphere_features.h
/// @brief The feature of each sphere (thesis 6.3.3 (a)-(d)): the radius gradient towards its
/// most significant power-diagram neighbours, and the spring-energy distance between features.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "uos/core/sphere_set.h"

namespace uos {

/// @brief At most this many arms per feature (the 4 largest neighbours, thesis 6.3.3 (c)).
constexpr int kFeatureArms = 4;

/// @brief The length given to an arm towards a missing neighbour: 1 + sin(arctan(-1)).
double missing_arm_length();

/// @brief A sphere's feature: one arm per neighbour, of length m = 1 + sin(arctan g) in
/// (0, 2) with g = (r_nbr - r) / |c_nbr - c| the radius gradient, pointing at the neighbour.
/// Arms [0, present) are real, sorted by decreasing neighbour radius; the remaining arms
/// stand for missing neighbours (g = -1) and have a length but no direction: in the spring
/// system they turn freely, so they add (|u| - |v|)^2 and never pull on the rotation.
struct SphereFeature {
    std::array<Eigen::Vector3d, kFeatureArms> arm{};  ///< m times the unit direction; zero when missing
    std::array<double, kFeatureArms> length{};        ///< |arm| (missing_arm_length() when missing)
    int present = 0;                                  ///< arms with a neighbour
};

/// @brief How far a power face may lie from its two spheres for them to count as neighbours
/// in a feature (local_power_neighbours' reach).
constexpr double kFeatureReach = 100.0;

/// @brief Features of every sphere from its local power-diagram neighbours
/// (local_power_neighbours with kFeatureReach: nearly collinear or coplanar centres add
/// neighbours whose faces lie far away and depend on rounding), keeping the 4 of largest
/// radius (of equal radii the nearest, then the lowest index).
/// @throws uos::Error for bad spheres.
std::vector<SphereFeature> sphere_features(const SphereSet& spheres);

/// @brief Lower bound of feature_distance(): the arm lengths paired in sorted order, i.e.
/// the squared distance between the two sorted length vectors. Rotation-free and cheap.
double feature_distance_bound(const SphereFeature& a, const SphereFeature& b);

/// @brief The feature distance: the minimum, over rotations R and over pairings of arms,
/// of the sum of squared distances between the tips of R(arm of a) and the paired arm of
/// b (the springs' energy at rest; 16 for four arms of length 2 against four of length 0,
/// the thesis's "maximum", though four arms that cancel against four pointing one way
/// reach 32).
/// @param rotation when given, receives the minimising R (a towards b). Where that pairing
///        leaves the rotation open (fewer than two independent arms) the one closest to
///        @p prior (the identity when none is given); between different pairings of equal
///        energy the first found wins.
/// @param prior the rotation to break ties towards (e.g. the models' global alignment).
double feature_distance(const SphereFeature& a, const SphereFeature& b,
                        Eigen::Matrix3d* rotation = nullptr, const Eigen::Matrix3d* prior = nullptr);

/// @brief feature_distance() when it is below @p give_up; otherwise some value >= give_up
/// (a lower bound of it), found sooner. For tests against a threshold.
double feature_distance_below(const SphereFeature& a, const SphereFeature& b, double give_up);

}  // namespace uos
