/// @file union_mesh.h
/// @brief The surface of a union of spheres as a watertight triangle mesh.
#pragma once
#include "uos/progress.h"
#include "uos/sphere_set.h"
#include "uos/surface_mesh_options.h"
#include "uos/triangle_mesh.h"

namespace uos {

/// @brief Mesh the boundary of the union: OpenVDB's ParticlesToLevelSet rasterises every
/// sphere into one narrow-band level set (the exact signed distance of the union near its
/// surface), which volumeToMesh polygonises (quads split into triangles). The result is
/// closed and consistently oriented (outward); it lies within a voxel of the union's surface.
/// @param progress reports "rasterize" and "mesh".
/// @throws uos::Error for an empty or bad set or options out of range.
TriangleMesh union_mesh(const SphereSet& spheres, const SurfaceMeshOptions& options = {},
                        const Progress& progress = {});

/// @brief The voxel size union_mesh() and blobby_mesh() use for @p options on @p spheres.
double surface_voxel_size(const SphereSet& spheres, const SurfaceMeshOptions& options);

}  // namespace uos
