/// @file mesh_io.h
/// @brief Read polygon meshes (.obj, .off, .ply, .stl) with CGAL's IO.
#pragma once
#include <string>

#include "uos/triangle_mesh.h"

namespace uos {

/// @brief Read a mesh file as a triangle soup; polygons are fan-triangulated.
/// @param path a .obj, .off, .ply or .stl file.
/// @throws uos::Error naming the file when it is missing, unreadable, empty or has NaN coordinates.
TriangleMesh read_mesh(const std::string& path);

}  // namespace uos
