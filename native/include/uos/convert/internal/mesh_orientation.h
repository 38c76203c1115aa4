/// @file mesh_orientation.h
/// @brief Orient a triangle soup so that every part faces outwards (for the winding number).
#pragma once
#include <cstddef>
#include <string>

#include "uos/core/triangle_mesh.h"

namespace uos {

/// @brief The soup oriented part by part, and what was changed.
struct OrientedMesh {
    TriangleMesh mesh;               ///< same triangles (degenerate ones dropped), welded, oriented
    std::size_t parts = 0;           ///< connected parts after welding equal vertices
    std::size_t flipped_parts = 0;   ///< parts whose faces were turned to face outwards
    std::size_t flipped_faces = 0;   ///< faces whose orientation differs from the input's
    bool inside_out = false;         ///< the input as a whole faced inwards (negative volume)
};

/// @brief Weld equal vertices (CGAL merge_duplicate_points_in_polygon_soup), orient each
/// connected part consistently (CGAL orient_polygon_soup, which duplicates non-manifold
/// vertices), then turn every part whose signed volume is negative. A part that encloses
/// nothing (a sheet) keeps the orientation CGAL gave it: its winding number is near zero
/// either way. Soups whose parts meet only at T-junctions stay separate parts.
/// @throws uos::Error when no triangle has three distinct vertices.
OrientedMesh orient_outward(const TriangleMesh& mesh);

/// @brief Signed volume of the triangles (divergence theorem about their centroid): positive
/// for a closed mesh facing outwards.
double signed_volume(const TriangleMesh& mesh);

}  // namespace uos
