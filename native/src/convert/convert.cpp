#include "uos/convert/convert.h"

#include <openvdb/tools/Count.h>
#include <tbb/task_group.h>

#include <chrono>
#include <cmath>
#include <sstream>

#include "uos/convert/internal/boundary_points.h"
#include "uos/convert/internal/classify_by_grid.h"
#include "uos/convert/internal/classify_by_normals.h"
#include "uos/convert/internal/delaunay_spheres.h"
#include "convert/view_ray_budget.h"
#include "core/number_text.h"
#include "uos/core/error.h"
#include "uos/core/mesh_to_level_set.h"
#include "uos/core/mesh_topology.h"
#include "uos/convert/internal/point_splats.h"
#include "uos/convert/internal/winding_number_solid.h"
#include "convert/model_scale.h"
#include "core/stage_timer.h"

namespace uos {

namespace {

using detail::StageTimer;

std::string fmt(double x) { return detail::number_text(x); }

/// Keep the spheres marked inside, apply the radius filter, sort, histogram.
void finish(ConvertResult& result, const std::vector<DelaunaySphere>& spheres,
            const std::vector<std::uint8_t>& inside, const ConvertOptions& options,
            std::vector<Vec3> centers = {}, std::vector<double> radii = {}) {
    for (std::size_t k = 0; k < spheres.size(); ++k)
        if (inside[k]) {
            centers.push_back(spheres[k].center);
            radii.push_back(spheres[k].radius);
        }
    result.delaunay_sphere_count = spheres.size();
    result.spheres = make_sphere_set(centers, radii);
    sort_canonical(result.spheres);
    detail::apply_min_radius(result, options.min_radius, options.histogram_bins);
}

/// convert_volume on a grid built in @p scale's working units (model_scale.h), the result in
/// model units.
ConvertResult convert_scaled_volume(const VolumeGrid& volume, const detail::ModelScale& scale,
                                    const ConvertOptions& options, const Progress& progress) {
    if (scale.identity()) return convert_volume(volume, options, progress);
    ConvertResult result = convert_volume(volume, scale.options(options), progress);
    scale.to_model(result);
    detail::apply_min_radius(result, options.min_radius, options.histogram_bins);
    return result;
}

void check_options(const ConvertOptions& o) {
    if (!(o.memory_limit_gb > 0))
        throw Error("memory limit must be a positive number of GB, got " + fmt(o.memory_limit_gb));
    if (!(o.min_radius >= 0) || !std::isfinite(o.min_radius))
        throw Error("min radius must be a finite number >= 0, got " + fmt(o.min_radius));
    if (o.histogram_bins < 1 || o.histogram_bins > kMaxHistogramBins)
        throw Error("histogram bins must be 1 to " + std::to_string(kMaxHistogramBins) + ", got " +
                    std::to_string(o.histogram_bins));
}

/// The lowest active value of @p grid (+infinity when nothing is active).
float lowest_value(const openvdb::FloatGrid& grid) {
    if (grid.activeVoxelCount() == 0) return std::numeric_limits<float>::infinity();
    return openvdb::tools::minMax(grid.tree()).min();
}

}  // namespace

ConvertResult convert_volume(const VolumeGrid& volume, const ConvertOptions& options,
                             const Progress& progress) {
    check_options(options);
    if (!volume.grid) throw Error("convert: no grid");
    const auto& xform = volume.grid->transform();
    if (!xform.isLinear() || !xform.hasUniformScale())
        throw Error("grid '" + volume.grid->getName() +
                    "' has a non-uniform or non-linear transform; spheres need cubic voxels");
    if (!std::isfinite(volume.threshold)) throw Error("threshold must be a finite number");

    const std::string name = "grid '" + volume.grid->getName() + "'";
    if (!std::isfinite(volume.grid->background()))
        throw Error(name + " has a NaN or infinite background value");
    for (auto it = volume.grid->cbeginValueOn(); it; ++it)
        if (!std::isfinite(*it))
            throw Error(name + ": voxel (" + std::to_string(it.getCoord().x()) + ", " +
                        std::to_string(it.getCoord().y()) + ", " + std::to_string(it.getCoord().z()) +
                        ") holds a NaN or infinite value");
    if (volume.grid->tree().hasActiveTiles() && volume.grid->activeVoxelCount() > (openvdb::Index64(1) << 28))
        throw Error(name + " has active tiles holding " + std::to_string(volume.grid->activeVoxelCount()) +
                    " voxels, too many to expand: prune or resample it first");

    ConvertResult result;
    result.voxel_size = xform.voxelSize()[0];
    StageTimer timer(result.stage_seconds);
    // Parts of the whole: the triangulation takes most of the time.
    auto points = boundary_points(volume, progress.slice(0.0, 0.05));
    timer.lap("boundary points");
    result.boundary_point_count = points.size();
    if (points.size() < 4) {
        float lo = 0, hi = 0;
        volume.grid->evalMinMax(lo, hi);
        throw Error("grid '" + volume.grid->getName() + "': no voxels cross the threshold " +
                    fmt(volume.threshold) + " (active values range from " + fmt(lo) + " to " + fmt(hi) +
                    ", background " + fmt(volume.grid->background()) + "; inside is " +
                    (volume.rule == InsideRule::Below ? "below" : "above") + " the threshold)");
    }
    const auto spheres = delaunay_spheres(points, progress.slice(0.05, 0.95));
    timer.lap("delaunay");
    const Progress classify = progress.slice(0.95, 1.0);
    classify.report("classify", 0.0);
    const auto inside = classify_by_grid(spheres, volume);
    timer.lap("classify");
    finish(result, spheres, inside, options);
    classify.report("classify", 1.0);
    if (options.keep_boundary_points) result.boundary_points = std::move(points);
    timer.lap("output");
    return result;
}

double mesh_voxel_size(const TriangleMesh& mesh, const ConvertOptions& options) {
    if (options.voxel_size != 0.0 && (!(options.voxel_size > 0) || !std::isfinite(options.voxel_size)))
        throw Error("voxel size must be a positive number, got " + fmt(options.voxel_size));
    if (options.voxel_size == 0.0 && options.resolution < 2)
        throw Error("resolution must be at least 2, got " + std::to_string(options.resolution));
    Vec3 lo, hi;
    mesh_bounds(mesh, lo, hi);
    const double longest = (hi - lo).maxCoeff();
    if (!(longest > 0)) throw Error("the mesh is flat or a single point: its bounding box has zero size");
    if (options.voxel_size == 0.0) return longest / options.resolution;
    // As --resolution: at least 2 voxels along the longest side, or nothing of the shape is left.
    if (options.voxel_size > longest / 2)
        throw Error("voxel size " + fmt(options.voxel_size) + " is over half the mesh's longest side (" +
                    fmt(longest) + "): use at most " + fmt(longest / 2));
    return options.voxel_size;
}

double estimate_mesh_route_bytes(const TriangleMesh& mesh, double voxel_size) {
    // About 1.5 boundary points per voxel face of surface and ~2 kB per boundary point for the
    // triangulation, spheres and the narrow band (measured on bunny00, see bench/).
    const double cells = mesh_area(mesh) / (voxel_size * voxel_size);
    return cells * 1.5 * 2048.0 + 64.0 * 1024 * 1024;
}

ConvertResult convert_mesh(const TriangleMesh& mesh, const ConvertOptions& options,
                           const Progress& progress) {
    check_options(options);
    validate_mesh(mesh, "mesh");
    require_area(mesh, "mesh");
    const double voxel = mesh_voxel_size(mesh, options);
    const double bytes = estimate_mesh_route_bytes(mesh, voxel);
    if (bytes > options.memory_limit_gb * 1e9)
        throw Error("voxel size " + fmt(voxel) + " would need about " + fmt(bytes / 1e9) +
                    " GB, over the memory limit of " + fmt(options.memory_limit_gb) +
                    " GB: use a larger voxel size or a lower resolution");

    // CGAL's topology check runs beside OpenVDB's scan conversion.
    MeshTopology topo;
    double t_topology = 0;
    tbb::task_group checks;
    checks.run([&] {
        const auto t = std::chrono::steady_clock::now();
        topo = mesh_topology(mesh);
        t_topology = std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
    });
    const auto t0 = std::chrono::steady_clock::now();
    const auto scale = detail::ModelScale::for_voxel(voxel);
    openvdb::FloatGrid::Ptr grid;
    try {
        // The level set takes about half of the time, the volume route the rest.
        const Progress level_set = progress.slice(0.0, 0.5);
        grid = scale.identity() ? mesh_to_level_set(mesh, voxel, level_set)
                                : mesh_to_level_set(scale.mesh(mesh), voxel / scale.factor, level_set);
    } catch (...) {
        checks.wait();
        throw;
    }
    const double t_level_set = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    checks.wait();
    grid->setName("mesh");
    // An open mesh may still enclose volume (OpenVDB's flood fill does not leak through
    // holes narrower than a voxel): warn; when it leaked, no voxel is deeper than a sheet.
    std::vector<std::string> warnings;
    const float deepest = lowest_value(*grid);
    if (!topo.closed) {
        const std::string not_closed = topo.is_polygon_mesh ? "the mesh is not closed (" +
                                                                  std::to_string(topo.border_edges) + " border edges)"
                                                            : "the mesh is not a closed manifold surface";
        if (!(deepest < -0.5f * float(voxel / scale.factor)))
            throw Error(not_closed + " and encloses no volume at voxel size " + fmt(voxel) +
                        ": OpenVDB's flood fill leaks through its holes. Close the holes or use a larger voxel size");
        warnings.push_back(not_closed + "; holes wider than a voxel may leave parts hollow");
    } else if (!(deepest < 0.0f)) {
        throw Error("the mesh encloses no volume at voxel size " + fmt(voxel) +
                    ": is it flat, or far thinner than a voxel?");
    }
    VolumeGrid volume;
    volume.grid = grid;
    volume.threshold = 0.0f;
    volume.rule = InsideRule::Below;
    ConvertResult result = convert_scaled_volume(volume, scale, options, progress.slice(0.5, 1.0));
    result.stage_seconds.insert(result.stage_seconds.begin(), {"mesh to level set", t_level_set});
    result.stage_seconds.insert(result.stage_seconds.begin(), {"mesh checks (concurrent)", t_topology});
    result.warnings.insert(result.warnings.begin(), warnings.begin(), warnings.end());
    return result;
}

namespace {

/// The winding-number solid of @p mesh (triangles or point splats) at @p options' voxel
/// size, then the volume route; the solid's stages and warnings go first.
ConvertResult convert_winding_solid(const TriangleMesh& mesh, bool orient, const ConvertOptions& options,
                                    const Progress& progress, std::vector<std::string> warnings = {},
                                    std::vector<std::pair<std::string, double>> stages = {}) {
    const double voxel = mesh_voxel_size(mesh, options);
    // The band and the solid's leaves cost about as much again as the level set's band.
    const double bytes = 1.25 * estimate_mesh_route_bytes(mesh, voxel);
    if (bytes > options.memory_limit_gb * 1e9)
        throw Error("voxel size " + fmt(voxel) + " would need about " + fmt(bytes / 1e9) +
                    " GB, over the memory limit of " + fmt(options.memory_limit_gb) +
                    " GB: use a larger voxel size or a lower resolution");
    if (options.shell_thickness > 0) {
        // The band the shells are made in is this thick: one over the whole model is no skin
        // of a sheet, and its cost grows with the cube of it.
        Vec3 lo, hi;
        mesh_bounds(mesh, lo, hi);
        const double longest = (hi - lo).maxCoeff();
        if (!(options.shell_thickness <= longest))
            throw Error("shell thickness " + fmt(options.shell_thickness) + " is over the mesh's longest side (" +
                        fmt(longest) + "): a sheet's shell is at most that thick");
    }
    const auto scale = detail::ModelScale::for_voxel(voxel);
    WindingSolidOptions wo;
    wo.voxel_size = voxel / scale.factor;
    wo.shell_thickness = options.shell_thickness > 0 ? options.shell_thickness / scale.factor : options.shell_thickness;
    wo.beta = options.winding_beta;
    wo.orient = orient;
    if (!orient) wo.subject = "the points";
    // The solid takes a little less than half of the time, the volume route the rest.
    const Progress solid_part = progress.slice(0.0, 0.45);
    WindingSolid solid = scale.identity() ? winding_number_solid(mesh, wo, solid_part)
                                          : winding_number_solid(scale.mesh(mesh), wo, solid_part);
    solid.grid->setName("winding number");
    VolumeGrid volume;
    volume.grid = solid.grid;
    volume.threshold = 0.0f;
    volume.rule = InsideRule::Below;
    ConvertResult result = convert_scaled_volume(volume, scale, options, progress.slice(0.45, 1.0));
    stages.insert(stages.end(), solid.stage_seconds.begin(), solid.stage_seconds.end());
    result.stage_seconds.insert(result.stage_seconds.begin(), stages.begin(), stages.end());
    result.shell_voxels = solid.shell_voxels;
    result.shell_thickness = solid.shell_thickness * scale.factor;
    if (solid.inside_out)
        warnings.push_back("the mesh faces inwards (its normals point into the solid): converted as if flipped");
    else if (solid.flipped_faces > 0)
        warnings.push_back(std::to_string(solid.flipped_faces) + " of " + std::to_string(solid.triangles) +
                           " faces faced inwards and were turned to face out");
    if (solid.shell_voxels > 0)
        warnings.push_back("surfaces that enclose nothing (sheets, fins or parts thinner than a voxel; about " +
                           fmt(double(solid.shell_voxels) * voxel * voxel * voxel / result.shell_thickness) +
                           " square units) were made shells " + fmt(result.shell_thickness) + " thick");
    result.warnings.insert(result.warnings.begin(), warnings.begin(), warnings.end());
    return result;
}

}  // namespace

ConvertResult convert_mesh_winding(const TriangleMesh& mesh, const ConvertOptions& options,
                                   const Progress& progress) {
    check_options(options);
    validate_mesh(mesh, "mesh");
    require_area(mesh, "mesh");
    return convert_winding_solid(mesh, true, options, progress);
}

ConvertResult convert_points_winding(const std::vector<Vec3>& points, const std::vector<Vec3>& normals,
                                     const ConvertOptions& options, const Progress& progress) {
    check_options(options);
    if (points.size() != normals.size())
        throw Error("points and normals differ in length (" + std::to_string(points.size()) + " vs " +
                    std::to_string(normals.size()) + ")");
    std::vector<Vec3> n(normals.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
        if (!points[i].allFinite() || !normals[i].allFinite())
            throw Error("point " + std::to_string(i) + " has a NaN or infinite coordinate or normal");
        const double len = normals[i].norm();
        if (!(len > 0)) throw Error("point " + std::to_string(i) + " has a zero normal");
        n[i] = normals[i] / len;
    }
    std::vector<std::pair<std::string, double>> stages;
    StageTimer timer(stages);
    const Progress splat_part = progress.slice(0.0, 0.05);
    splat_part.report("point areas", 0.0);
    const std::vector<double> areas = point_areas(points);
    std::vector<std::string> warnings;
    if (oriented_points_volume(points, n, areas) < 0) {
        for (auto& d : n) d = -d;
        warnings.push_back("the normals point inwards (into the solid): converted as if flipped");
    }
    const TriangleMesh splats = oriented_point_splats(points, n, areas);
    splat_part.report("point areas", 1.0);
    timer.lap("point splats");
    return convert_winding_solid(splats, false, options, progress.slice(0.05, 1.0), warnings, stages);
}

ConvertResult convert_oriented_points(const std::vector<Vec3>& points,
                                      const std::vector<Vec3>& directions,
                                      const ConvertOptions& options, const Progress& progress) {
    check_options(options);
    if (points.size() != directions.size())
        throw Error("points and directions differ in length (" + std::to_string(points.size()) + " vs " +
                    std::to_string(directions.size()) + ")");
    for (std::size_t i = 0; i < points.size(); ++i)
        if (!points[i].allFinite() || !directions[i].allFinite())
            throw Error("point " + std::to_string(i) + " has a NaN or infinite coordinate or direction");
    ConvertResult result;
    StageTimer timer(result.stage_seconds);
    result.boundary_point_count = points.size();
    const auto spheres = delaunay_spheres(points, progress);
    timer.lap("delaunay");
    const auto inside = classify_by_normals(spheres, points, directions);
    timer.lap("classify");
    finish(result, spheres, inside, options);
    if (options.keep_boundary_points) result.boundary_points = points;
    return result;
}

ConvertResult convert_scan(const RangeScan& input, const ConvertOptions& options,
                           const VerificationOptions& verification, const Progress& progress) {
    check_options(options);
    check_verification_options(verification);  // before the Delaunay step, not after it
    RangeScan scan = input;
    validate_scan(scan, "scan");
    ConvertResult result;
    StageTimer timer(result.stage_seconds);
    result.boundary_point_count = scan.size();
    result.view_count = scan.views.size();
    if (scan.size() < 4)
        throw Error("a scan needs at least 4 points, got " + std::to_string(scan.size()));
    detail::check_view_ray_budget(scan, verification);  // the ray limit too, before the Delaunay step
    // The verification, when there is one, takes most of the time.
    const double verifying = verification.method == Verification::None ? 1.0 : 0.15;
    const auto spheres = delaunay_spheres(scan.points, progress.slice(0.0, verifying));
    timer.lap("delaunay");
    auto inside = classify_by_normals(spheres, scan.points, scan.directions);
    // A sphere larger than the points' bounding sphere cannot lie inside what they bound:
    // such spheres come from flat (degenerate) tetrahedra of coplanar points.
    Vec3 lo = scan.points[0], hi = scan.points[0];
    for (const auto& p : scan.points) {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
    }
    const double bounding_radius = 0.5 * (hi - lo).norm();
    for (std::size_t k = 0; k < spheres.size(); ++k)
        if (inside[k] && !(spheres[k].radius <= bounding_radius)) inside[k] = 0;
    for (auto f : inside) result.four_dot_inside += f;
    timer.lap("four-dot test");
    result.verification = verify_scan_spheres(spheres, inside, scan, verification, progress.slice(verifying, 1.0));
    timer.lap("verification");
    // Points no kept sphere touches (a sheet seen from one side only, or all their spheres
    // removed) get a skin sphere just behind them, so every point lies on the union's surface.
    std::vector<Vec3> skin_centers;
    std::vector<double> skin_radii;
    if (verification.skin_radius >= 0) {
        const double spacing = result.verification.spacing > 0 ? result.verification.spacing
                                                                : estimate_point_spacing(scan.points);
        const double r = verification.skin_radius > 0 ? verification.skin_radius : spacing;
        std::vector<std::uint8_t> touched(scan.size(), 0);
        for (std::size_t k = 0; k < spheres.size(); ++k)
            if (inside[k])
                for (auto v : spheres[k].vertices) touched[v] = 1;
        const auto unique = distinct_point_indices(scan.points);
        for (std::size_t i : unique)
            if (!touched[i]) {
                skin_centers.push_back(scan.points[i] - r * scan.directions[i]);
                skin_radii.push_back(r);
            }
        result.skin_spheres = skin_radii.size();
    }
    finish(result, spheres, inside, options, std::move(skin_centers), std::move(skin_radii));
    if (options.keep_boundary_points) result.boundary_points = scan.points;
    return result;
}

ConvertResult convert_mesh_raycast(const TriangleMesh& mesh, const ConvertOptions& options,
                                   const RayCastOptions& rays, const VerificationOptions& verification,
                                   const Progress& progress) {
    check_options(options);
    check_verification_options(verification);
    const auto t0 = std::chrono::steady_clock::now();
    RayCastOptions ray_options = rays;
    ray_options.memory_limit_gb = options.memory_limit_gb;
    const RangeScan scan = ray_cast_mesh(mesh, ray_options, progress.slice(0.0, 0.05));
    const double t_rays = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ConvertResult result = convert_scan(scan, options, verification, progress.slice(0.05, 1.0));
    result.stage_seconds.insert(result.stage_seconds.begin(), {"ray casting", t_rays});
    result.voxel_size = scan.spacing;
    return result;
}

ConvertResult convert_mesh_vertices(const TriangleMesh& mesh, const ConvertOptions& options,
                                    const Progress& progress) {
    check_options(options);
    validate_mesh(mesh, "mesh");
    const OrientedPoints oriented = outward_vertex_normals(mesh);
    if (oriented.points.empty())
        throw Error("the mesh cannot be oriented (CGAL could not make a polygon mesh of it); "
                    "use the volume route");
    ConvertResult result = convert_oriented_points(oriented.points, oriented.directions, options, progress);
    if (!oriented.closed)
        result.warnings.push_back("the mesh is not closed: outward normals may be wrong on some parts");
    return result;
}

namespace detail {

void apply_min_radius(ConvertResult& result, double min_radius, int bins) {
    const std::size_t before = result.spheres.size();
    if (min_radius > 0) result.spheres = filter_min_radius(result.spheres, min_radius);
    const std::size_t small = before - result.spheres.size();
    result.removed_small += small;
    result.histogram = radius_histogram(result.spheres.radii, bins);
    if (result.spheres.empty()) {
        if (small > 0)
            throw Error("all " + std::to_string(small) + " inside spheres are smaller than min radius " +
                        fmt(min_radius));
        throw Error("no Delaunay sphere is inside: the source encloses no volume at this resolution");
    }
}

}  // namespace detail

}  // namespace uos
