/// @file mesh_to_level_set.h
/// @brief A triangle mesh as a narrow-band level set (OpenVDB meshToLevelSet).
#pragma once
#include <openvdb/openvdb.h>

#include "uos/core/progress.h"
#include "uos/core/triangle_mesh.h"

namespace uos {

/// @brief Scan-convert @p mesh at cubic voxels of @p voxel_size, world space, with a
/// 3-voxel half band. OpenVDB decides the sign by flood fill from outside, so flipped faces
/// and several parts give the right solid; a mesh with holes wider than a voxel may have
/// no inside at all, which the caller reports.
/// @param progress reports "mesh to level set" and may cancel.
openvdb::FloatGrid::Ptr mesh_to_level_set(const TriangleMesh& mesh, double voxel_size,
                                          const Progress& progress = {});

}  // namespace uos
