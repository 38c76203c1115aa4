/// @file morph_path.h
/// @brief The path a matched sphere's centre follows in an in-between (thesis 6.4.4).
#pragma once
#include <Eigen/Core>

#include "uos/core/sphere_set.h"

namespace uos {

/// @brief A screw path: at time t in [0, 1] the centre is
///   center + Rot(axis, t * angle) (from - center) + t * pitch * axis,
/// the rotation about the line through @c center along the unit @c axis. A straight line
/// has angle 0, axis the unit direction and pitch the length; a circular arc has pitch 0.
/// (This is the formula the Blender morph node group evaluates with Vector Rotate.)
struct MorphPath {
    Vec3 center = Vec3::Zero();
    Vec3 axis = Vec3::UnitX();
    double angle = 0.0;  ///< radians, in [0, pi]
    double pitch = 0.0;  ///< advance along the axis over the whole path
};

/// @brief The straight line from @p from to @p to.
MorphPath straight_path(const Vec3& from, const Vec3& to);

/// @brief Rotations below this (radians) give straight paths.
constexpr double kMinArcAngle = 0.01;

/// @brief The arc from @p from to @p to that turns by @p rotation (the matched spheres'
/// local rotation): the screw motion with that rotation's axis and angle taking @p from to
/// @p to, a circular arc when the move is perpendicular to the axis. Rotations below
/// kMinArcAngle give the straight line (the arc would be within angle/8 of it, and its far
/// pivot would spoil single-precision evaluation).
MorphPath arc_path(const Vec3& from, const Vec3& to, const Eigen::Matrix3d& rotation);

/// @brief The point of @p path at time @p t (from at 0, to at 1).
Vec3 point_on_path(const MorphPath& path, const Vec3& from, double t);

}  // namespace uos
