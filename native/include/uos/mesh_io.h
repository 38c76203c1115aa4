/// @file mesh_io.h
/// @brief Read and write polygon meshes (.obj, .off, .ply, .stl) with CGAL's IO.
#pragma once
#include <string>

#include "uos/triangle_mesh.h"

namespace uos {

/// @brief Read a mesh file as a triangle soup; polygons are fan-triangulated.
/// @param path a .obj, .off, .ply or .stl file.
/// @throws uos::Error naming the file when it is missing, unreadable, empty or has NaN coordinates.
TriangleMesh read_mesh(const std::string& path);

/// @brief Write @p mesh to @p path (.obj, .off, .ply or .stl, by its extension), through a
/// temporary file renamed into place, so a failure leaves any existing file as it was.
/// @throws uos::Error naming the file for an unknown extension or a failed write.
void write_mesh(const std::string& path, const TriangleMesh& mesh);

}  // namespace uos
