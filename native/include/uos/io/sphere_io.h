/// @file sphere_io.h
/// @brief Sphere-set files: a PLY point cloud with float x, y, z, radius per vertex.
#pragma once
#include <string>

#include "uos/core/sphere_set.h"

namespace uos {

/// @brief Write @p spheres to @p path, binary little-endian unless @p ascii.
/// @throws uos::Error naming the file when it cannot be written, or naming the sphere when a
/// value is NaN or infinite, a radius is negative, or a value is beyond a float's range (the
/// file holds floats); then nothing is written. The file is written to a temporary name first
/// and renamed, so a failed write leaves an existing file untouched.
void write_spheres(const std::string& path, const SphereSet& spheres, bool ascii = false);

/// @brief Read an ascii or binary PLY with vertex properties x, y, z and radius
/// (float or double; other properties are ignored).
/// @throws uos::Error naming the file when it is missing, not PLY, lacks radius, or has
/// non-finite values or negative radii.
SphereSet read_spheres(const std::string& path);

}  // namespace uos
