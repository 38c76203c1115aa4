/// @file blobby_mesh.h
/// @brief A blobby (soft-object) surface over a sphere set (thesis 2.2.4; Blinn, Wyvill).
#pragma once
#include "uos/core/progress.h"
#include "uos/core/sphere_set.h"
#include "uos/surface/surface_mesh_options.h"
#include "uos/core/triangle_mesh.h"

namespace uos {

/// @brief The soft-object kernel of Wyvill et al.: 1 - 4/9 a^6 + 17/9 a^4 - 22/9 a^2 for
/// a = d / R in [0, 1], 0 beyond (finite support, smooth at R); evaluated as
/// u^2 (5 + 4u) / 9 with u = 1 - a^2, which keeps its relative precision near a = 1.
double soft_object_kernel(double a);

/// @brief Mesh the blobby surface F = 1/2 of F(x) = sum_i w_i K(|x - c_i| / R_i): each
/// sphere is an atom with isolation radius r_i and radius of influence R_i = r_i + @p blend,
/// weighted (w_i = 1/2 / K(r_i / R_i)) so that a lone atom's surface is its sphere; atoms
/// closer than about @p blend merge smoothly. The field is sampled on an OpenVDB grid and
/// meshed with volumeToMesh, so the mesh is closed and oriented outward. Spheres whose
/// centres and radii agree to within kSurfaceMergeTolerance voxels are one atom at their
/// mean with their count as weight (exact for identical spheres), and the grid is centred on
/// the spheres.
/// @param blend the influence margin (the thesis's v/2), world units: > 0 and at least 1e-6 of the largest radius.
/// @param progress reports "field" and "mesh".
/// @throws uos::Error for an empty or bad set, a blend <= 0 or below 1e-6 of the largest radius, options out of range or a grid
/// too large (check_surface_grid in union_mesh.h).
TriangleMesh blobby_mesh(const SphereSet& spheres, double blend, const SurfaceMeshOptions& options = {},
                         const Progress& progress = {});

}  // namespace uos
