/// @file surface_mesh_options.h
/// @brief How a surface of a sphere set is sampled and meshed (union_mesh, blobby_mesh).
#pragma once

namespace uos {

/// @brief Grid and meshing options.
struct SurfaceMeshOptions {
    /// Voxel size of the sampling grid in world units; 0 picks 1/200 of the set's bounding
    /// box diagonal (finer when the smallest sphere is below 1.5 voxels, down to 1/600).
    double voxel_size = 0.0;
    /// OpenVDB volumeToMesh adaptivity in [0, 1]: 0 keeps every voxel's polygon, larger
    /// values merge flat regions into fewer triangles.
    double adaptivity = 0.0;
};

}  // namespace uos
