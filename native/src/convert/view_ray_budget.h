// The view-ray limit checked before the Delaunay step (internal to the library).
#pragma once
#include "uos/convert/internal/scan_verification.h"

namespace uos::detail {

/// @brief Throw uos::Error when the view rays @p options ask for on @p scan would be over
/// 50 million over the points' bounds alone (the verification's own check, after the
/// Delaunay step, also counts the kept spheres' bounds), and for the bad fields
/// check_verification_options refuses. Estimates the spacing (a kd-tree pass) only when
/// view rays run on a scan without one.
void check_view_ray_budget(const RangeScan& scan, const VerificationOptions& options);

}  // namespace uos::detail
