/// @file classify_by_grid.h
/// @brief Inside/outside test of Delaunay spheres against the volume (thesis 3.2.1 step 4).
#pragma once
#include <cstdint>
#include <vector>

#include "uos/convert/internal/delaunay_spheres.h"
#include "uos/core/volume_grid.h"

namespace uos {

/// @brief 1 for each sphere that is inside. A sphere that holds a voxel centre takes that
/// voxel's class (the voxel nearest its centre); one that holds none takes the class of the
/// trilinearly interpolated value at its centre (trilinear interpolation is linear along
/// grid edges, the interpolation that made the boundary points).
std::vector<std::uint8_t> classify_by_grid(const std::vector<DelaunaySphere>& spheres,
                                           const VolumeGrid& volume);

}  // namespace uos
