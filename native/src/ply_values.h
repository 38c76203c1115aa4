// The values of a PLY element's scalar properties, whatever their numeric types (internal).
#pragma once
#include <string>
#include <vector>

#include "ply_header.h"

namespace uos::detail {

/// @brief The values of the scalar properties @p names of element @p element of the PLY file
/// @p path (header @p h), as doubles: one vector per name, one value per element. Reads any
/// numeric type, ascii or binary of either byte order; skips the elements before it and list
/// properties.
/// @throws uos::Error naming the file: a missing or list property, a count the file cannot
/// hold, a body that ends early, an ascii word that is not a number (with its line), a value
/// that is NaN or infinite (with the element's index).
std::vector<std::vector<double>> read_ply_values(const std::string& path, const PlyHeader& h,
                                                 const PlyElement& element, const std::vector<std::string>& names);

}  // namespace uos::detail
