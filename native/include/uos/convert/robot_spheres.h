/// @file robot_spheres.h
/// @brief Conservative sphere sets for every link of a robot, within one total budget.
#pragma once
#include <cstddef>
#include <map>
#include <string>
#include <vector>

#include "uos/io/link_spheres.h"
#include "uos/core/progress.h"
#include "uos/io/robot_model.h"
#include "uos/core/triangle_mesh.h"

namespace uos {

/// @brief What to make.
struct RobotSphereOptions {
    std::size_t budget = 0;  ///< total spheres over all links with geometry
    /// Spheres for named links, taken from the budget first (each at least 1).
    std::map<std::string, std::size_t> overrides;
    /// Dense spheres (the fit's candidates): voxels along a link's longest side. Doubled (up
    /// to twice) for a link whose count exceeds its candidates.
    int resolution = 64;
    int segments = 48;       ///< round primitives: vertices around (primitive_meshes.h)
};

/// @brief @p link's geometries as one mesh in the link frame: each mesh file's vertices
/// scaled per axis, primitives made by primitive_meshes.h, then placed by the geometry's
/// origin. Empty for a link without geometry.
/// @throws uos::Error naming the link and the file for a mesh file that cannot be read.
TriangleMesh link_mesh(const RobotLink& link, int segments = 48);

/// @brief Split @p budget over links with the surface areas @p areas (all > 0).
///
/// The links of @p overrides (by @p names) get their numbers first. The rest R is shared
/// among the others in proportion to their areas: a link whose share R a / sum(a) is below 1
/// gets 1 and leaves the sharing (repeated until none is below 1); the remaining shares are
/// rounded by largest remainder (ties to the earlier link), so the numbers sum to exactly
/// @p budget and each is at least 1.
/// @throws uos::Error for an override naming none of @p names or asking for 0, overrides
/// summing to more than @p budget (or, when they name every link, to another number), or a
/// budget smaller than the number of links.
std::vector<std::size_t> split_budget(const std::vector<std::string>& names, const std::vector<double>& areas,
                                      std::size_t budget, const std::map<std::string, std::size_t>& overrides);

/// @brief Every link of @p robot in its order, with its joint to the parent (origin, kind,
/// axis, limits) and, for a link with geometry, conservative spheres fitted in its own frame:
/// its link_mesh (a mesh that is not closed, or several geometries, are first replaced by
/// the closed surface of their solid: where the winding number exceeds 1/2, the union of
/// overlapping parts, at voxels of 1 / (2 resolution) of the longest side, meshed by
/// OpenVDB one voxel outside it, so that it holds the parts' edges and corners), dense
/// spheres by convert_mesh, then
/// fit_spheres with conservative = true and the link's share of the budget (split_budget by
/// surface area). Links without geometry get no spheres.
/// @param progress reports "link NAME" per link (fraction: links done) and the steps' stages.
/// @throws uos::Error naming the link for a bad budget or a failed step.
std::vector<LinkSpheres> robot_spheres(const RobotModel& robot, const RobotSphereOptions& options,
                                       const Progress& progress = {});

}  // namespace uos
