/// @file mesh_to_level_set.h
/// @brief A triangle mesh as a narrow-band level set (OpenVDB meshToLevelSet).
#pragma once
#include <openvdb/openvdb.h>

#include "uos/core/progress.h"
#include "uos/core/triangle_mesh.h"

namespace uos {

/// @brief The most voxel faces of surface (area / voxel size^2) mesh_to_level_set takes:
/// 1.7e8 of them took over 24 GB (OpenVDB's scan conversion keeps several grids besides the band).
constexpr double kMaxLevelSetSurfaceFaces = 5e7;

/// @brief Scan-convert @p mesh at cubic voxels of @p voxel_size, world space, with a
/// 3-voxel half band. OpenVDB decides the sign by flood fill from outside, so flipped faces
/// and several parts give the right solid; a mesh with holes wider than a voxel may have
/// no inside at all, which the caller reports.
/// @param progress reports "mesh to level set" and may cancel.
/// @throws uos::Error for a bad mesh or voxel size, a mesh over a million voxels along a
/// side, or a surface over kMaxLevelSetSurfaceFaces voxel faces (area / voxel_size^2).
openvdb::FloatGrid::Ptr mesh_to_level_set(const TriangleMesh& mesh, double voxel_size,
                                          const Progress& progress = {});

}  // namespace uos
