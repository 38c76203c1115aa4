/// @file sphere_parts.h
/// @brief Segmentation of a sphere set into parts along its skeleton (thesis 6.3.2).
#pragma once
#include <cstdint>
#include <vector>

#include "uos/core/sphere_set.h"

namespace uos {

/// @brief How to cut the skeleton graph.
struct PartOptions {
    /// A triangle of the skeleton with an angle above this (degrees, in (90, 180)) is
    /// skinny: its longest edge is dropped (thesis 6.3.2).
    double skinny_angle_degrees = 150.0;
    /// Parts with fewer spheres than this are merged into the neighbouring part they
    /// share most skeleton edges with, and no cut leaves fewer on either side; 0 or 1:
    /// no merging.
    std::uint32_t min_part_size = 3;
};

/// @brief A label per sphere.
struct SphereParts {
    std::vector<std::uint32_t> part;  ///< part of each sphere, in [0, count), numbered by each part's lowest sphere
    std::uint32_t count = 0;
};

/// @brief Split @p spheres into parts. The skeleton is the regular triangulation's edges
/// (power_neighbours) minus the edges between disjoint spheres and the longest edge of each
/// skinny triangle; chains of spheres with at most two skeleton neighbours form tubular
/// parts (thesis), and each connected set of spheres where three or more skeleton edges
/// meet is split further by normalized cuts of the skeleton weighted by the spheres'
/// contact circles, so that fused parts such as a palm and its fingers come apart (beyond
/// the thesis, which leaves 3D branching regions open). Spheres without skeleton edges
/// join the part of the sphere they intersect whose power cell holds their centre, or
/// form parts of their own. A part never spans separate pieces of the union.
/// Deterministic for a given input; sphere_parts.cpp states the rules and constants.
/// @throws uos::Error for bad spheres or a skinny angle outside (90, 180).
SphereParts segment_spheres(const SphereSet& spheres, const PartOptions& options = {});

}  // namespace uos
