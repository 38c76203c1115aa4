/// @file sphere_parts.h
/// @brief Segmentation of a sphere set into parts along its skeleton (thesis 6.3.2).
#pragma once
#include <cstdint>
#include <vector>

#include "uos/sphere_set.h"

namespace uos {

/// @brief How to cut the skeleton graph.
struct PartOptions {
    /// A triangle of the skeleton with an angle above this (degrees) is skinny: its
    /// longest edge is dropped (thesis 6.3.2).
    double skinny_angle_degrees = 150.0;
    /// Parts with fewer spheres than this are merged into the neighbouring part they
    /// share most skeleton edges with.
    std::uint32_t min_part_size = 3;
};

/// @brief A label per sphere.
struct SphereParts {
    std::vector<std::uint32_t> part;  ///< part of each sphere, in [0, count)
    std::uint32_t count = 0;
};

/// @brief Split @p spheres into parts: the skeleton is the regular triangulation's edges
/// (power_neighbours) minus the edges between disjoint spheres and the longest edge of each
/// skinny triangle; chains of spheres with at most two skeleton neighbours form tubular
/// parts (fingers, limbs) and the spheres where three or more skeleton edges meet form the
/// branching parts they attach to (palm, body). Deterministic for a given input.
/// @throws uos::Error for bad spheres or options out of range.
SphereParts segment_spheres(const SphereSet& spheres, const PartOptions& options = {});

}  // namespace uos
