/// @file redundant_spheres.h
/// @brief Spheres that add no volume to a union (thesis 4.2.3), found with the power
/// diagram (CGAL's Regular_triangulation_3).
#pragma once
#include <cstddef>
#include <vector>

#include "uos/core/progress.h"
#include "uos/core/sphere_set.h"

namespace uos {

/// @brief Indices (ascending) of the spheres whose ball does not meet their power cell
/// {x : |x - c_i|^2 - r_i^2 <= |x - c_j|^2 - r_j^2 for all j}; such a sphere lies inside
/// the union of the other spheres. Removing all of them at once keeps the union unchanged;
/// of several identical spheres all but the lowest index are reported. The criterion is
/// sufficient, not necessary: a sphere covered jointly by several others may still meet its
/// cell and is then kept. Floating-point slack only ever keeps a borderline sphere.
/// @param progress reports "redundant".
/// @throws uos::Error for a non-positive radius or a non-finite value.
std::vector<std::size_t> find_redundant_spheres(const SphereSet& spheres, const Progress& progress = {});

/// @brief @p spheres without the redundant ones; @p kept (optional) receives the indices kept.
SphereSet remove_redundant_spheres(const SphereSet& spheres, std::vector<std::size_t>* kept = nullptr,
                                   const Progress& progress = {});

}  // namespace uos
