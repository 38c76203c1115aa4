/// @file sphere_set.h
/// @brief A set of spheres: the product's central data type.
#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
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

/// @brief The set with one sphere per distinct centre, the largest of those sharing it (the
/// others lie inside it, so the union is the same): exact duplicates and concentric spheres
/// collapse. Spatial structures (Kd-trees, triangulations) degenerate on repeated points
/// (CGAL's Kd_tree recurses once per duplicate), so sphere-set operations call this first.
/// The kept spheres stay in input order (of each group the largest, ties to the lowest
/// index); @p representative (optional) receives, for every input sphere, the index in the
/// result of the sphere that contains it.
SphereSet merge_concentric(const SphereSet& spheres, std::vector<std::uint32_t>* representative = nullptr);

/// @brief @p spheres without the spheres whose centre shares a grid cell (of diagonal
/// @p tolerance) with a larger (or equal, earlier) kept sphere's: every dropped sphere lies
/// inside a kept one grown by @p tolerance, so the union moves by at most @p tolerance.
/// Identical spheres keep one; close spheres in neighbouring cells may both stay.
/// Kept spheres stay in input order; a tolerance <= 0 keeps all. @p kept (optional)
/// receives the input index of each kept sphere.
SphereSet merge_within(const SphereSet& spheres, double tolerance, std::vector<std::uint32_t>* kept = nullptr);

/// @brief Sort spheres by (x, y, z, r) so that equal inputs give byte-identical outputs.
void sort_canonical(SphereSet& spheres);

}  // namespace uos
