// The mesh file readers behind uos::read_mesh, one per format (internal to the library).
// Each validates before it trusts: counts against the file, index ranges, finite values,
// faces of at least three corners, nothing left over; uos::Error names the file and the line
// (or element). Polygons are fanned into triangles.
#pragma once
#include <string>
#include <string_view>
#include <vector>

#include "uos/core/triangle_mesh.h"

namespace uos::detail {

TriangleMesh read_off_mesh(const std::string& path);  ///< Geomview OFF, ascii ([ST][C][N][4]OFF)
TriangleMesh read_obj_mesh(const std::string& path);  ///< Wavefront OBJ (v and f lines)
TriangleMesh read_stl_mesh(const std::string& path);  ///< STL, ascii or binary; equal corners merged
TriangleMesh read_ply_mesh(const std::string& path);  ///< PLY faces (vertex_indices), any numeric types
/// glTF/GLB, FBX, COLLADA, 3DS through Assimp: node transforms and units applied, meshes merged
TriangleMesh read_assimp_mesh(const std::string& path);

/// @brief Appends the polygon @p corners (indices into @p mesh's vertices) as a fan of
/// triangles. @throws uos::Error prefixed by @p where when it has fewer than three corners
/// or a corner is out of range.
void add_polygon(TriangleMesh& mesh, const std::vector<long long>& corners, const std::string& where);

}  // namespace uos::detail
