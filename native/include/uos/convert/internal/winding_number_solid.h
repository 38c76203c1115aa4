/// @file winding_number_solid.h
/// @brief The solid a person sees in any triangle soup: a level set signed by the generalized
/// winding number (w > 1/2 inside), with sheets thickened into shells.
#pragma once
#include <openvdb/openvdb.h>

#include <cstddef>
#include <string>
#include <vector>

#include "uos/core/progress.h"
#include "uos/core/triangle_mesh.h"

namespace uos {

/// @brief Options of the winding-number solid.
struct WindingSolidOptions {
    double voxel_size = 0.0;       ///< cubic voxels, world units (required, > 0)
    /// Surfaces that enclose nothing (sheets, fins, parts thinner than a voxel) become
    /// shells this thick, world units; 0 = 2 voxels; negative = none (they vanish).
    double shell_thickness = 0.0;
    double beta = 2.0;             ///< accuracy of the fast winding number (fast_winding_number.h)
    /// Weld and orient the parts outwards first (mesh_orientation.h); false: take the
    /// triangles as they are (oriented point splats, whose normals say where outside is).
    bool orient = true;
    std::string subject = "the mesh";  ///< names the input in errors ("the points")
};

/// @brief The signed grid and what was found on the way.
struct WindingSolid {
    openvdb::FloatGrid::Ptr grid;  ///< world space; inside below 0; |value| <= band width
    double shell_thickness = 0.0;  ///< the thickness used (0 when there are no sheets)
    std::size_t triangles = 0;     ///< triangles used (welded, without degenerate ones)
    std::size_t shell_voxels = 0;  ///< voxels inside shells only (by sheets that bound nothing)
    std::size_t parts = 0;         ///< connected parts (mesh_orientation.h)
    std::size_t flipped_parts = 0, flipped_faces = 0;
    bool inside_out = false;       ///< the whole mesh faced inwards; converted as if flipped
    std::size_t evaluations = 0;   ///< winding numbers evaluated
    std::vector<std::pair<std::string, double>> stage_seconds;
};

/// @brief Build the winding-number solid of @p mesh.
///
/// Steps: weld and orient every part outwards (mesh_orientation.h; unless told not to); an unsigned distance
/// band around the triangles (OpenVDB meshToUnsignedDistanceField; 3 voxels, or 2 past the
/// shells); the fast winding number (fast_winding_number.h) signs every voxel of the band's
/// 8^3 leaves by w > 1/2, keeping its distance so the surface stays exact to the triangles
/// (voxels within 1.75 voxels of a triangle get their own w, farther ones that of a voxel
/// within sqrt 3 voxels; w is first taken at beta = 1.2 and again at @c beta where it is
/// within 0.15 of 1/2). Outside the band, w at the corners and centre of every 8^3 block: a
/// block whose nine values agree (|w - 1/2| > 0.15) is an inside tile or left outside; any
/// other block (the w = 1/2 surface spanning a hole) is signed voxel by voxel. Shells: an
/// outside band voxel with no voxel of w > 3/4 within half the thickness plus 1.5 voxels
/// lies by a surface that bounds nothing; its value becomes its distance minus half the
/// thickness, which unites a shell of that thickness with the solid.
/// @param progress reports "orient", "distance band", "winding number" and "shells" and may cancel.
/// @throws uos::Error for a bad voxel size or thickness, a mesh spanning over a million
/// voxels, or a solid that is empty with no sheet to thicken.
WindingSolid winding_number_solid(const TriangleMesh& mesh, const WindingSolidOptions& options,
                                  const Progress& progress = {});

}  // namespace uos
