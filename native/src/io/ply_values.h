// The body of a PLY file read as numbers, whatever their types (internal to the library).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "io/ply_header.h"

namespace uos::detail {

/// What to read of one element: scalar properties by name and at most one list property.
struct PlyColumns {
    std::vector<std::string> scalars;
    std::string list;  ///< empty: none
};

/// The values read of one element.
struct PlyElementValues {
    std::vector<std::vector<double>> scalars;  ///< one vector per requested name, one value per element
    std::vector<std::uint64_t> list_start;     ///< element i's list is list_items[list_start[i], list_start[i+1])
    std::vector<double> list_items;
};

/// @brief Reads the whole body of the PLY file @p path (header @p h): for element k the
/// columns @p wanted[k] (missing entries or empty columns: skipped). Any numeric type, ascii
/// or binary of either byte order.
/// @throws uos::Error naming the file: a missing property (or a list asked as a scalar, or
/// the reverse, or a name asked for twice), a count the file cannot hold (checked before
/// anything is allocated), a body that ends early, data after the last element, an ascii
/// word that is not a number or a line with too few or too many values (with its line), a
/// scalar that is NaN or infinite (with the element's index).
std::vector<PlyElementValues> read_ply_body(const std::string& path, const PlyHeader& h,
                                            const std::vector<PlyColumns>& wanted);

/// @brief The scalar properties @p names of @p element (one of @p h's elements): one vector
/// per name. Reads (and checks) the whole body, as read_ply_body does.
std::vector<std::vector<double>> read_ply_values(const std::string& path, const PlyHeader& h,
                                                 const PlyElement& element, const std::vector<std::string>& names);

}  // namespace uos::detail
