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
/// A header line `comment scan_spacing D` gives the sample spacing delta.
#pragma once
#include <string>

#include "uos/range_scan.h"

namespace uos {

/// @brief True when @p path is a PLY file whose header declares no face element and whose
/// vertices have no radius property (so it is a point cloud, not a mesh or a sphere set).
/// @throws uos::Error naming the file when it is missing or not PLY.
bool is_point_cloud_ply(const std::string& path);

/// @brief Read a point-cloud PLY (ascii or binary) into a scan.
/// @throws uos::Error naming the file when it is missing, not PLY, holds no points, has
/// non-finite values or zero directions, or says nothing of where its points were seen from.
RangeScan read_point_cloud(const std::string& path);

/// @brief Write @p scan as a binary (or ascii) PLY: view_x/y/z per point, or nx/ny/nz when
/// no point has a view, or a scanner_position comment when it is one perspective view;
/// the spacing as a comment when known. Written to a temporary file and renamed.
/// @throws uos::Error naming the file when it cannot be written, or when the scan mixes
/// scanner positions with other views (write one file per scanner).
void write_point_cloud(const std::string& path, const RangeScan& scan, bool ascii = false);

}  // namespace uos
