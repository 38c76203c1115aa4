/// @file transform_fit.h
/// @brief Least-squares transforms between matched points (thesis 6.4.1) and applying a
/// transform to a sphere set.
#pragma once
#include <Eigen/Core>

#include "uos/core/sphere_set.h"

namespace uos {

/// @brief The class of transform to fit.
enum class TransformKind {
    Rigid,       ///< rotation and translation
    Similarity,  ///< rotation, uniform scale and translation
    Affine,      ///< any 3x3 matrix and translation
};

/// @brief The least-squares transform of class @p kind taking @p src onto @p dst, as a 4x4
/// matrix acting on column vectors (x' = L x + t). Rigid: the weighted Kabsch solution
/// minimising sum_i w_i |T(src_i) - dst_i|^2 (never a reflection). Similarity: the same
/// rotation with Horn's symmetric scale s = sqrt(spread(dst) / spread(src)) (the minimiser
/// of sum_i w_i |sqrt(s) R a_i - b_i / sqrt(s)|^2 over centred points, which noise in the
/// pairing does not bias as the one-sided scale), counting the radii in both spreads when
/// @p src_radii and @p dst_radii are given. Affine: the 12-unknown linear least squares.
/// Where the points leave the rotation open (collinear points: the turn about their line;
/// all at one point: any rotation, and then a pure translation) it is the one closest to
/// @p prior (the identity when none is given).
/// @throws uos::Error when the counts differ, a weight is negative, the weights sum to 0,
///         or the points cannot fix the class (affine needs 4 points not in one plane; a
///         similarity of source points that coincide needs the radii for its scale).
Eigen::Matrix4d fit_transform(const PointArray& src, const PointArray& dst,
                              const Eigen::VectorXd& weights, TransformKind kind,
                              const Eigen::VectorXd* src_radii = nullptr,
                              const Eigen::VectorXd* dst_radii = nullptr,
                              const Eigen::Matrix3d* prior = nullptr);

/// @brief The rotation nearest the linear part of @p transform (polar decomposition; never
/// a reflection).
Eigen::Matrix3d rotation_part(const Eigen::Matrix4d& transform);

/// @brief The factor by which @p transform scales radii: |det L|^(1/3).
double transform_scale(const Eigen::Matrix4d& transform);

/// @brief Centres mapped by @p transform, radii scaled by transform_scale() (exact for
/// similarities; the volume-preserving choice for affine maps, which turn balls into ellipsoids).
SphereSet transform_spheres(const SphereSet& spheres, const Eigen::Matrix4d& transform);

}  // namespace uos
