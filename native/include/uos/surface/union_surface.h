/// @file union_surface.h
/// @brief Points on the boundary of a union of spheres, and a query for "inside the union".
#pragma once
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "uos/core/sphere_set.h"

namespace uos {

/// @brief A spatial index over a sphere set (a hierarchy of uniform grids, one level per
/// radius octave) answering whether a point lies inside the union. Holds a reference: the
/// sphere set must outlive it.
class UnionIndex {
public:
    explicit UnionIndex(const SphereSet& spheres);
    ~UnionIndex();
    UnionIndex(UnionIndex&&) noexcept;

    /// @brief True when @p p lies strictly inside some sphere other than @p skip
    /// (deeper than @p eps).
    bool inside(const Vec3& p, double eps = 0.0, std::size_t skip = std::size_t(-1)) const;
    /// @brief max over the spheres near @p p of (r - |p - c|): > 0 inside the union (the depth
/// in the deepest sphere); -infinity when no sphere is near.
    double depth(const Vec3& p) const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

/// @brief Samples of the union's surface: points spread over every sphere (about one per
/// @p spacing x @p spacing of area, Fibonacci lattice) that no other sphere holds.
/// Every point of the union's surface is within about @p spacing of a sample. Of spheres
/// within 1e-6 x @p spacing of a larger one (identical copies, say) only that one is sampled.
/// @param owners when given, receives for each sample the index of the sphere it lies on.
std::vector<Vec3> sample_union_surface(const SphereSet& spheres, double spacing,
                                       std::vector<std::uint32_t>* owners = nullptr);

/// @brief Samples of the union's creases: the circles where two spheres meet, at about
/// @p spacing along each circle, keeping the points no third sphere holds. These are where
/// the union's surface folds inwards, so where a union lies deepest below a surface it
/// approximates. Pairs are found by brute force: meant for sets of up to some thousands.
/// @param owners when given, receives for each sample the two spheres it lies on.
std::vector<Vec3> sample_union_creases(const SphereSet& spheres, double spacing,
                                       std::vector<std::array<std::uint32_t, 2>>* owners = nullptr);

}  // namespace uos
