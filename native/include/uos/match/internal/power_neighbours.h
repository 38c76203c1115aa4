/// @file power_neighbours.h
/// @brief Neighbours of each sphere in the power diagram (the regular triangulation's edges).
#pragma once
#include <cstdint>
#include <vector>

#include "uos/core/sphere_set.h"

namespace uos {

/// @brief For each sphere, the spheres whose power cells share a face with its cell: the
/// edges of CGAL's Regular_triangulation_3 of the weighted points (c, r^2). A sphere hidden
/// in the triangulation (its cell is empty: it lies in the union of others, or duplicates
/// another) has no neighbours. Lists are sorted by index, without repeats.
/// @throws uos::Error for bad spheres.
std::vector<std::vector<std::uint32_t>> power_neighbours(const SphereSet& spheres);

/// @brief The power neighbours whose shared face is local: for spheres i and j, let m be the
/// point of the segment c_i c_j where their powers agree (it lies in the plane of their face)
/// and L = |c_i - c_j| + r_i + r_j; the pair is kept when the face comes within
/// @p reach * L of m. Centres in (nearly) degenerate position (collinear, coplanar,
/// cospherical, up to rounding) give power cells that also meet far away, along thin
/// slivers, in faces that depend on the rounding; those are dropped.
/// @param ratio (optional, for tests) receives, per sphere, the distance / L of every
///        triangulation edge at it, in no particular order.
/// @throws uos::Error for bad spheres or a negative reach.
std::vector<std::vector<std::uint32_t>> local_power_neighbours(const SphereSet& spheres, double reach,
                                                               std::vector<std::vector<double>>* ratio = nullptr);

}  // namespace uos
