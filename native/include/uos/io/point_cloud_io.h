/// @file point_cloud_io.h
/// @brief Range scans and oriented point clouds as PLY files (the input of thesis 3.3).
///
/// A point-cloud PLY has a vertex element with x, y, z (float or double) and no faces, and
/// says where each point was seen from in one of three ways:
///  - nx, ny, nz: an outward normal per point (nothing is known about what lies along it);
///  - view_x, view_y, view_z: a unit direction per point from the point towards its viewer,
///    orthographic (points with exactly equal directions form one view);
///  - a header line `comment scanner_position X Y Z`: every point was seen from a scanner
///    at that position (one file per scan).
/// When a file says it in more than one way, the scanner position wins over per-point
/// directions, and view_x/y/z win over nx/ny/nz.
/// A header line `comment scan_spacing D` (D finite and > 0) gives the sample spacing delta.
#pragma once
#include <string>

#include "uos/core/range_scan.h"

namespace uos {

/// @brief True when @p path is a PLY file whose header declares no face element and whose
/// vertices have no radius property (so it is a point cloud, not a mesh or a sphere set).
/// @throws uos::Error naming the file when it is missing or not PLY.
bool is_point_cloud_ply(const std::string& path);

/// @brief Read a point-cloud PLY (ascii or binary, any property order) into a scan.
///
/// x, y, z are read as doubles (all float or all double in the file); normals and view
/// directions are normalised. Points with bitwise equal view_x/y/z (as read) form one
/// orthographic view; views are numbered in the order of their first point. With a scanner
/// position every point is in view 0 and its direction is the unit vector to the scanner.
/// Other vertex properties and other elements (e.g. a face element) are ignored.
/// @throws uos::Error naming the file when it is missing, not PLY, holds no points, has
/// non-finite values or zero directions (naming the point, or the line of an ascii file),
/// has a point at the scanner position, has a bad scanner_position or scan_spacing comment,
/// or says nothing of where its points were seen from.
RangeScan read_point_cloud(const std::string& path);

/// @brief Write @p scan as a binary (or ascii) PLY: view_x/y/z per point, or nx/ny/nz when
/// no point has a view, or a scanner_position comment when it is one perspective view;
/// the spacing as a comment when known. Written to a temporary file and renamed.
///
/// Points are stored as double (read back exactly); directions as float (unit, to float
/// precision); the scanner position and spacing with 17 significant digits. A point in an
/// orthographic view is written with its view's direction, so orthographic views whose
/// directions are equal as floats come back as one view; views no point uses are dropped.
/// @throws uos::Error naming the file, before writing anything, when the scan is not valid
/// (validate_scan) or empty, mixes scanner positions with other views (write one file per
/// scanner), mixes points without a view with viewed points, has a point at its scanner's
/// position or a direction that is not its view's (more than 1e-6 off), or an orthographic
/// view with a zero direction; and when the file cannot be written (an existing file is
/// then left untouched).
void write_point_cloud(const std::string& path, const RangeScan& scan, bool ascii = false);

}  // namespace uos
