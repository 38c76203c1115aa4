/// @file power_neighbours.h
/// @brief Neighbours of each sphere in the power diagram (the regular triangulation's edges).
#pragma once
#include <cstdint>
#include <vector>

#include "uos/sphere_set.h"

namespace uos {

/// @brief For each sphere, the spheres whose power cells share a face with its cell: the
/// edges of CGAL's Regular_triangulation_3 of the weighted points (c, r^2). A sphere hidden
/// in the triangulation (its cell is empty: it lies in the union of others, or duplicates
/// another) has no neighbours. Lists are sorted by index, without repeats.
/// @throws uos::Error for bad spheres.
std::vector<std::vector<std::uint32_t>> power_neighbours(const SphereSet& spheres);

}  // namespace uos
