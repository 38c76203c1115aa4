/// @file sphere_set.h
/// @brief A set of spheres: the product's central data type.
#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace uos {

using Vec3 = Eigen::Vector3d;
/// N x 3 row-major array of points (maps 1:1 onto a numpy (N, 3) array).
using PointArray = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;

/// @brief Centres and radii of a union of spheres, in world units.
struct SphereSet {
    PointArray centers;      ///< N x 3
    Eigen::VectorXd radii;   ///< N

    std::size_t size() const { return static_cast<std::size_t>(radii.size()); }
    bool empty() const { return radii.size() == 0; }
};

/// @brief Throws uos::Error when centres and radii differ in count, a centre is not finite
/// or a radius is not positive and finite; @p what (a step or file name) starts the message,
/// which names the sphere.
void validate_spheres(const SphereSet& spheres, const std::string& what);

/// @brief Build a SphereSet from parallel vectors.
SphereSet make_sphere_set(const std::vector<Vec3>& centers, const std::vector<double>& radii);

/// @brief Keep only the spheres whose radius is at least @p min_radius.
SphereSet filter_min_radius(const SphereSet& spheres, double min_radius);

/// @brief Sort spheres by (x, y, z, r) so that equal inputs give byte-identical outputs.
void sort_canonical(SphereSet& spheres);

}  // namespace uos
