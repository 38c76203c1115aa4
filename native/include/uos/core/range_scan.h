/// @file range_scan.h
/// @brief Boundary points with the direction each was seen from: range scans, ray-cast
/// samples of a model, and oriented point clouds (the input of thesis 3.3).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "uos/core/sphere_set.h"

namespace uos {

/// @brief Where one scan was taken from: an orthographic view (rays along -direction) or a
/// scanner at a position (rays fan out from it).
struct ScanView {
    Vec3 direction = Vec3::Zero();  ///< unit, from the object towards the viewer (orthographic)
    Vec3 position = Vec3::Zero();   ///< the scanner's position (perspective)
    bool has_position = false;      ///< true: a scanner at @c position; false: orthographic
};

/// @brief Boundary points, each with the direction it was seen from.
///
/// A point either belongs to a view (@c view[i] >= 0: it was seen along a ray of that view,
/// so the segment from it towards its viewer is known to be empty) or has only a direction
/// (@c view[i] == -1, e.g. an outward normal: nothing is known about what lies along it).
struct RangeScan {
    std::vector<Vec3> points;
    std::vector<Vec3> directions;     ///< per point, unit, from the point towards its viewer
    std::vector<std::int32_t> view;   ///< per point: index into @c views, or -1
    std::vector<ScanView> views;
    double spacing = 0.0;             ///< sample spacing delta of the scans; 0 when unknown

    std::size_t size() const { return points.size(); }
};

/// @brief Throws uos::Error (starting with @p what) when the arrays differ in length, a
/// point or direction is not finite, a direction is zero, a view index is out of range, a
/// view is not finite, the spacing is negative, or a point seen from a scanner lies at it or
/// has a direction not towards it. Directions are normalised in place (zero directions of
/// points seen from a scanner are set towards it).
void validate_scan(RangeScan& scan, const std::string& what);

/// @brief The point where the sight line of point @p i ends: its scanner's position, or
/// (orthographic or direction only) the point moved @p reach along its direction.
Vec3 sight_line_end(const RangeScan& scan, std::size_t i, double reach);

/// @brief Append the points of @p more to @p scan (views renumbered); the spacing becomes
/// the larger of the two (unknown when either is unknown; @p more's when @p scan was empty).
void append_scan(RangeScan& scan, const RangeScan& more);

}  // namespace uos
