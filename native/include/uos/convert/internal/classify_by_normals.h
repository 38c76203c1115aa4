/// @file classify_by_normals.h
/// @brief The four-dot-product test (thesis 3.3.1, used for mesh vertices in 3.5).
#pragma once
#include <cstdint>
#include <vector>

#include "uos/convert/internal/delaunay_spheres.h"

namespace uos {

/// @brief 1 for each sphere whose four defining points all see its outside:
/// (p_i - centre) . d_i > 0 for the direction d_i each point is seen from (an outward normal
/// for mesh vertices). A point with a zero direction fails the test.
std::vector<std::uint8_t> classify_by_normals(const std::vector<DelaunaySphere>& spheres,
                                              const std::vector<Vec3>& points,
                                              const std::vector<Vec3>& directions);

}  // namespace uos
