/// @file boundary_points.h
/// @brief Boundary points of a volume (thesis 3.2.1 step 1).
#pragma once
#include <vector>

#include "uos/core/progress.h"
#include "uos/core/sphere_set.h"
#include "uos/core/volume_grid.h"

namespace uos {

/// @brief One point per 6-connected pair of neighbouring inside/outside voxels, placed on
/// the segment between the two voxel centres where the linearly interpolated value equals
/// the threshold.
/// @param volume the grid and its inside rule. Every pair with at least one active voxel is
///        visited, an inactive neighbour counting with its (background or tile) value, so
///        narrow-band level sets and sparse fog grids both work; active tiles are expanded.
/// @param progress reports "boundary points".
/// @return world-space points, in a deterministic order (the grid's leaf order).
std::vector<Vec3> boundary_points(const VolumeGrid& volume, const Progress& progress = {});

}  // namespace uos
