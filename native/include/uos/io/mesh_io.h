/// @file mesh_io.h
/// @brief Read polygon meshes (.obj .off .ply .stl with the library's own readers; .gltf .glb
/// .fbx .dae .3ds through Assimp) and write them (.obj .off .ply .stl with CGAL's writers).
#pragma once
#include <string>
#include <vector>

#include "uos/core/triangle_mesh.h"

namespace uos {

/// @brief The extensions read_mesh reads (lower case, with the dot).
const std::vector<std::string>& mesh_file_extensions();

/// @brief Read a mesh file as a triangle soup; polygons are fan-triangulated.
///
/// Scene formats (glTF/GLB, FBX, COLLADA, 3DS) go through Assimp: every mesh of the file is
/// placed by its node transforms (the scene's rest pose) and they are merged into one soup,
/// corners at equal positions welded. Units: COLLADA's `<unit meter>` and FBX's unit scale
/// are applied, so those files come in metres; glTF is metres by definition; OBJ, OFF, PLY,
/// STL and 3DS have no unit and keep their numbers. Axes stay as written (COLLADA's up axis
/// is not applied: URDF meshes are read in the link frame).
/// @param path a file with one of mesh_file_extensions().
/// @throws uos::Error naming the file when it is missing, unreadable, of another format,
/// empty (no triangles) or has non-finite coordinates.
TriangleMesh read_mesh(const std::string& path);

/// @brief Write @p mesh to @p path (.obj, .off, .ply or .stl, by its extension), through a
/// temporary file renamed into place, so a failure leaves any existing file as it was.
/// @throws uos::Error naming the file for an unknown extension or a failed write.
void write_mesh(const std::string& path, const TriangleMesh& mesh);

}  // namespace uos
