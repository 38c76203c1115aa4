/// @file volume_overlap.h
/// @brief Volume overlap (intersection over union) of a union of spheres and a closed mesh.
#pragma once
#include "uos/core/progress.h"
#include "uos/core/sphere_set.h"
#include "uos/core/triangle_mesh.h"

namespace uos {

/// @brief Volumes of the solid bounded by a mesh, of the union, and of their intersection.
struct VolumeOverlap {
    double mesh_volume = 0.0;
    double union_volume = 0.0;
    double intersection = 0.0;
    double iou = 0.0;        ///< intersection / (mesh_volume + union_volume - intersection)
    double cell_size = 0.0;  ///< the sampling grid's spacing
    double accuracy = 0.0;   ///< stated bound on the absolute error of iou
};

/// @brief Volume IoU of the union of @p spheres and the solid bounded by the closed
/// @p mesh, by sampling both on one grid of spacing @p cell_size over their common bounds.
/// @param cell_size the grid spacing; 0 picks 1/256 of the longest side of the bounds.
/// @param progress reports "overlap".
/// Spheres within 1e-6 of a cell of a larger one are merged first (merge_within).
/// @throws uos::Error for an invalid or open mesh, a grid over 2^31 cells, or balls that
/// would fill over 2e11 cells in all.
VolumeOverlap union_mesh_overlap(const SphereSet& spheres, const TriangleMesh& mesh,
                                 double cell_size = 0.0, const Progress& progress = {});

}  // namespace uos
