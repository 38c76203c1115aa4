/// @file union_mesh.h
/// @brief The surface of a union of spheres as a watertight triangle mesh.
#pragma once
#include <functional>

#include "uos/core/progress.h"
#include "uos/core/sphere_set.h"
#include "uos/surface/surface_mesh_options.h"
#include "uos/core/triangle_mesh.h"

namespace uos {

/// @brief Mesh the boundary of the union: OpenVDB's ParticlesToLevelSet rasterises every
/// sphere into one narrow-band level set (the exact signed distance of the union near its
/// surface), which volumeToMesh polygonises (quads split into triangles). The result is
/// closed and consistently oriented (outward); it lies within a voxel of the union's surface.
/// Spheres within kSurfaceMergeTolerance voxels of a larger one are merged into it first
/// (merge_within in sphere_set.h: identical or nearly identical spheres cost one sphere, not thousands), and
/// the grid is in voxel units centred on the spheres (any scale and any offset from the
/// origin keep full precision).
/// @param progress reports "rasterize" (and is asked about cancelling during it) and "mesh".
/// @throws uos::Error for an empty or bad set, options out of range, or a grid too large
/// (check_surface_grid: the message gives the smallest voxel size that would do).
TriangleMesh union_mesh(const SphereSet& spheres, const SurfaceMeshOptions& options = {},
                        const Progress& progress = {});

/// @brief The voxel size union_mesh() and blobby_mesh() use for @p options on @p spheres.
double surface_voxel_size(const SphereSet& spheres, const SurfaceMeshOptions& options);

/// @brief Merge distance of union_mesh() and blobby_mesh(), in voxels.
constexpr double kSurfaceMergeTolerance = 0.1;

/// @brief The most voxel visits union_mesh() or blobby_mesh() will make (under a minute on
/// two cores; a simplified bunny of 33,000 spheres takes 2.5e9, the dense one of 200,000
/// 4e10); beyond it they fail with a message instead of running for many minutes.
constexpr double kMaxSurfaceVoxelVisits = 4e9;

/// @brief The most voxels union_mesh() or blobby_mesh() will fill (about 1 GB: every voxel
/// inside a sphere is written, 5 bytes each at the peak).
constexpr double kMaxSurfaceVoxels = 2e8;

/// @brief How far (in voxels) the surface grids may reach from their centre: mesh points
/// are float in voxel units there, 1/16 voxel apart at this distance.
constexpr double kMaxSurfaceGridExtent = 1 << 20;

/// @brief The point the surface grids are centred on (the middle of the centres' bounds).
Vec3 surface_grid_origin(const SphereSet& spheres);

/// @brief Throws uos::Error (starting with @p what) when meshing @p spheres at @p voxel
/// would reach beyond kMaxSurfaceGridExtent voxels from surface_grid_origin(), visit more
/// than kMaxSurfaceVoxelVisits voxels or fill more than kMaxSurfaceVoxels (the message gives
/// the smallest voxel size within the limits): @p reach_of(r) is how far a sphere of radius
/// r reaches (world units), @p work_of(r / voxel) the voxels visited for it; @p margin the
/// band in voxels.
void check_surface_grid(const SphereSet& spheres, double voxel, double margin,
                        const std::function<double(double)>& reach_of,
                        const std::function<double(double)>& work_of, const char* what);

}  // namespace uos
