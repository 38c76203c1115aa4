// Bindings of the convert stage (uos/convert/): the conversion routes of meshes, scans,
// grids and points, ray casting, and the budget fit.
#include <cmath>
#include <limits>

#include "binding_support.h"
#include "uos/convert/conversion_route.h"
#include "uos/convert/convert.h"
#include "uos/convert/fit_spheres.h"
#include "uos/convert/ray_cast_sampling.h"
#include "uos/core/volume_grid.h"

namespace uos::bindings {
namespace {

InsideRule to_rule(const std::string& s) {
    if (s == "below") return InsideRule::Below;
    if (s == "above") return InsideRule::Above;
    throw Error("inside must be 'below' or 'above', got '" + s + "'");
}

struct PyResult {
    ConvertResult r;
};

ConvertOptions options_for(double min_radius, bool keep) {
    ConvertOptions o;
    o.min_radius = min_radius;
    o.keep_boundary_points = keep;
    return o;
}

}  // namespace

void bind_convert(py::module_& m) {
    py::class_<PyResult>(m, "ConvertResult", "What a conversion made and measured.")
        .def_property_readonly("centers", [](const PyResult& p) { return p.r.spheres.centers; })
        .def_property_readonly("radii", [](const PyResult& p) { return p.r.spheres.radii; })
        .def_property_readonly("boundary_point_count", [](const PyResult& p) { return p.r.boundary_point_count; })
        .def_property_readonly("delaunay_sphere_count", [](const PyResult& p) { return p.r.delaunay_sphere_count; })
        .def_property_readonly("removed_small", [](const PyResult& p) { return p.r.removed_small; })
        .def_property_readonly("voxel_size", [](const PyResult& p) { return p.r.voxel_size; })
        .def_property_readonly("histogram_edges", [](const PyResult& p) { return py::array_t<double>(py::ssize_t(p.r.histogram.edges.size()), p.r.histogram.edges.data()); })
        .def_property_readonly("histogram_counts", [](const PyResult& p) { return py::array_t<std::uint64_t>(py::ssize_t(p.r.histogram.counts.size()), p.r.histogram.counts.data()); })
        .def_property_readonly("warnings", [](const PyResult& p) { return p.r.warnings; })
        .def_property_readonly("stage_seconds", [](const PyResult& p) {
            py::dict d;
            for (const auto& [k, v] : p.r.stage_seconds) d[py::str(k)] = v;
            return d;
        })
        .def_property_readonly("boundary_points", [](const PyResult& p) { return points_array(p.r.boundary_points); })
        .def_property_readonly("four_dot_inside", [](const PyResult& p) { return p.r.four_dot_inside; })
        .def_property_readonly("removed_by_sight_lines", [](const PyResult& p) { return p.r.verification.removed_by_sight_lines; })
        .def_property_readonly("removed_by_view_rays", [](const PyResult& p) { return p.r.verification.removed_by_view_rays; })
        .def_property_readonly("verification", [](const PyResult& p) { return std::string(verification_name(p.r.verification.method)); })
        .def_property_readonly("verification_delta", [](const PyResult& p) { return p.r.verification.delta; })
        .def_property_readonly("scan_spacing", [](const PyResult& p) { return p.r.verification.spacing; })
        .def_property_readonly("view_count", [](const PyResult& p) { return p.r.view_count; })
        .def_property_readonly("skin_spheres", [](const PyResult& p) { return p.r.skin_spheres; })
        .def_property_readonly("shell_voxels", [](const PyResult& p) { return p.r.shell_voxels; })
        .def_property_readonly("shell_thickness", [](const PyResult& p) { return p.r.shell_thickness; })
        .def_property_readonly("route", [](const PyResult& p) { return p.r.route; })
        .def_property_readonly("route_reason", [](const PyResult& p) { return p.r.route_reason; })
        .def("__len__", [](const PyResult& p) { return p.r.spheres.size(); })
        .def("__repr__", [](const PyResult& p) {
            return "<uos.ConvertResult " + std::to_string(p.r.spheres.size()) + " spheres from " +
                   std::to_string(p.r.boundary_point_count) + " boundary points>";
        });
    // The routes, their names and defaults are the library's (conversion_route.h).
    m.def("routes",
          [] {
              std::vector<std::pair<std::string, std::string>> out;
              for (Route r : all_routes()) out.emplace_back(route_name(r), route_description(r));
              return out;
          },
          "[(name, description)] of every route, in menu order: auto, volume, winding, vertices, raycast, scan.");
    m.def("choose_mesh_route",
          [](const DoubleArray& vertices, const IndexArray& triangles, const std::string& source) {
              const TriangleMesh mesh = to_mesh(vertices, triangles);
              const Route requested = parse_route(source);
              const RouteChoice c = without_gil([&] { return choose_mesh_route(mesh, requested); });
              return py::make_tuple(std::string(route_name(c.route)), c.reason);
          },
          py::arg("vertices"), py::arg("triangles"), py::kw_only(), py::arg("source") = "auto",
          "(route name, reason) the mesh takes for `source`: 'auto' gives 'volume' for a closed mesh and "
          "'winding' otherwise, with the reason; another mesh route is returned as is with reason ''.");
    const MeshConversionOptions defaults;
    m.def("convert_mesh",
          [](const DoubleArray& vertices, const IndexArray& triangles, const std::string& source,
             double voxel_size, int resolution, int views, const std::string& verification,
             double shell_thickness, double min_radius,
             double memory_limit_gb, bool keep, const py::object& progress) {
              TriangleMesh mesh = to_mesh(vertices, triangles);
              MeshConversionOptions o;
              o.route = parse_route(source);
              o.convert.voxel_size = voxel_size;
              o.convert.resolution = resolution;
              o.convert.shell_thickness = shell_thickness;
              o.convert.min_radius = min_radius;
              o.convert.memory_limit_gb = memory_limit_gb;
              o.convert.keep_boundary_points = keep;
              o.views = views;
              o.verification.method = parse_verification(verification);
              const Progress p = to_progress(progress);
              return PyResult{without_gil([&] { return convert_mesh_route(mesh, o, p); })};
          },
          py::arg("vertices"), py::arg("triangles"), py::kw_only(), py::arg("source") = route_name(defaults.route),
          py::arg("voxel_size") = defaults.convert.voxel_size, py::arg("resolution") = defaults.convert.resolution,
          py::arg("views") = defaults.views,
          py::arg("verification") = verification_name(defaults.verification.method),
          py::arg("shell_thickness") = defaults.convert.shell_thickness,
          py::arg("min_radius") = defaults.convert.min_radius,
          py::arg("memory_limit_gb") = defaults.convert.memory_limit_gb,
          py::arg("keep_boundary_points") = defaults.convert.keep_boundary_points,
          py::arg("progress") = py::none(),
          "Convert a world-space triangle mesh to a union of spheres by the route `source` names (see routes(); "
          "'auto': 'volume' for a closed mesh, 'winding' otherwise). .route and .route_reason say which and why.");
    m.def("convert_scan",
          [](const RangeScan& scan, const std::string& source, const std::string& verification, double delta,
             double tolerance, int views, double voxel_size, int resolution, double shell_thickness,
             double min_radius, double memory_limit_gb, bool keep, const py::object& progress) {
              MeshConversionOptions o;
              o.route = parse_route(source);
              o.verification.method = parse_verification(verification);
              o.verification.delta = delta;
              o.verification.tolerance = tolerance;
              o.verification.views = views;
              o.convert = options_for(min_radius, keep);
              o.convert.voxel_size = voxel_size;
              o.convert.resolution = resolution;
              o.convert.shell_thickness = shell_thickness;
              o.convert.memory_limit_gb = memory_limit_gb;
              const Progress p = to_progress(progress);
              return PyResult{without_gil([&] { return convert_scan_route(scan, o, p); })};
          },
          py::arg("scan"), py::kw_only(), py::arg("source") = route_name(defaults.route),
          py::arg("verification") = verification_name(defaults.verification.method),
          py::arg("delta") = defaults.verification.delta, py::arg("tolerance") = defaults.verification.tolerance,
          py::arg("views") = defaults.verification.views, py::arg("voxel_size") = defaults.convert.voxel_size,
          py::arg("resolution") = defaults.convert.resolution,
          py::arg("shell_thickness") = defaults.convert.shell_thickness,
          py::arg("min_radius") = defaults.convert.min_radius,
          py::arg("memory_limit_gb") = defaults.convert.memory_limit_gb,
          py::arg("keep_boundary_points") = defaults.convert.keep_boundary_points, py::arg("progress") = py::none(),
          "Convert a range scan or point cloud. source 'auto' or 'scan': the scan route (thesis 3.3: four-dot-product "
          "test, then verification by view rays or sight lines); 'winding': the points' own winding number (each "
          "point stands for the area around it; normals are fitted to points that have view directions only), at "
          "voxel_size or resolution, sheets of points becoming shells. .route says which.");
    m.def("convert_vdb",
          [](const std::string& path, const std::string& grid, std::optional<double> threshold,
             std::optional<std::string> inside, double min_radius, bool keep, const py::object& progress) {
              const Progress p = to_progress(progress);
              const ConvertOptions o = options_for(min_radius, keep);
              return PyResult{without_gil([&] {
                  VolumeGrid v = default_volume(read_vdb_grid(path, grid));
                  if (threshold) v.threshold = static_cast<float>(*threshold);
                  if (inside) v.rule = to_rule(*inside);
                  try {
                      return convert_volume(v, o, p);
                  } catch (const Cancelled&) {
                      throw;
                  } catch (const Error& e) {
                      throw Error(path + ": " + e.what());
                  }
              })};
          },
          py::arg("path"), py::kw_only(), py::arg("grid") = "", py::arg("threshold") = py::none(),
          py::arg("inside") = py::none(), py::arg("min_radius") = 0.0,
          py::arg("keep_boundary_points") = false, py::arg("progress") = py::none(),
          "Convert a scalar grid of a .vdb file (spheres in the file's world space).");
    m.def("convert_dense",
          [](const FloatArray& values, double voxel_size, std::array<double, 3> origin, double threshold,
             const std::string& inside, double min_radius, bool keep, const py::object& progress) {
              if (values.ndim() != 3) throw Error("values must be an (nx, ny, nz) array");
              const Progress p = to_progress(progress);
              const ConvertOptions o = options_for(min_radius, keep);
              VolumeGrid v;
              v.rule = to_rule(inside);
              v.threshold = static_cast<float>(threshold);
              const float* data = values.data();
              const int nx = int(values.shape(0)), ny = int(values.shape(1)), nz = int(values.shape(2));
              return PyResult{without_gil([&] {
                  // Outside background: voxels beyond the array are outside.
                  const float margin = std::max(1.0f, std::abs(v.threshold));
                  const float bg = v.rule == InsideRule::Below ? v.threshold + margin : v.threshold - margin;
                  v.grid = grid_from_dense(data, nx, ny, nz, voxel_size, origin.data(), bg);
                  return convert_volume(v, o, p);
              })};
          },
          py::arg("values"), py::kw_only(), py::arg("voxel_size") = 1.0,
          py::arg("origin") = std::array<double, 3>{0, 0, 0}, py::arg("threshold") = 0.0,
          py::arg("inside") = "below", py::arg("min_radius") = 0.0, py::arg("keep_boundary_points") = false,
          py::arg("progress") = py::none(), "Convert a dense voxel array to a union of spheres.");
    m.def("convert_points",
          [](const DoubleArray& points, const DoubleArray& directions, double min_radius, bool keep,
             const py::object& progress) {
              const auto pts = to_points(points, "points");
              const auto dirs = to_points(directions, "directions");
              const Progress p = to_progress(progress);
              const ConvertOptions o = options_for(min_radius, keep);
              return PyResult{without_gil([&] { return convert_oriented_points(pts, dirs, o, p); })};
          },
          py::arg("points"), py::arg("directions"), py::kw_only(), py::arg("min_radius") = 0.0,
          py::arg("keep_boundary_points") = false, py::arg("progress") = py::none(),
          "Points with view directions (outward normals), classified by the four-dot-product test.");
    m.def("fit_spheres",
          [](const DoubleArray& centers, const DoubleArray& radii, const DoubleArray& vertices,
             const IndexArray& triangles, std::int64_t count, bool conservative, const py::object& progress) {
              if (count < 1) throw Error("fit: the sphere count must be at least 1, got " + std::to_string(count));
              const SphereSet s = to_spheres(centers, radii);
              const TriangleMesh mesh = to_mesh(vertices, triangles);
              FitOptions o;
              o.count = std::size_t(count);
              o.conservative = conservative;
              const Progress p = to_progress(progress);
              FitResult r = without_gil([&] { return fit_spheres(mesh, s, o, p); });
              PySimplified out;
              out.spheres = std::move(r.spheres);
              out.error_bound = std::numeric_limits<double>::infinity();
              out.hausdorff = r.distance.hausdorff;
              out.mean_distance = r.distance.mean;
              out.worst_gap = r.worst_gap;
              out.worst_protrusion = r.worst_protrusion;
              out.cover_certified = r.cover_certified;
              return out;
          },
          py::arg("centers"), py::arg("radii"), py::arg("vertices"), py::arg("triangles"), py::arg("count"),
          py::kw_only(), py::arg("conservative") = false, py::arg("progress") = py::none(),
          "Budget fit: choose and refine `count` spheres close to the mesh surface (two-sided Hausdorff and "
          "mean distance); conservative=True keeps the mesh's solid inside the union.");

    m.def("view_directions", [](int count) { return points_array(view_directions(count)); }, py::arg("count"),
          "(count, 3) unit directions: cube faces (6), + corners (14), + edges (26), else a Fibonacci lattice.");

    m.def("ray_cast_mesh",
          [](const DoubleArray& vertices, const IndexArray& triangles, int views, int resolution, double spacing,
             double shell_thickness, const py::object& progress) {
              const TriangleMesh mesh = to_mesh(vertices, triangles);
              RayCastOptions o;
              o.views = views;
              o.resolution = resolution;
              o.spacing = spacing;
              o.shell_thickness = shell_thickness;
              const Progress p = to_progress(progress);
              return without_gil([&] { return ray_cast_mesh(mesh, o, p); });
          },
          py::arg("vertices"), py::arg("triangles"), py::kw_only(), py::arg("views") = 14,
          py::arg("resolution") = 128, py::arg("spacing") = 0.0, py::arg("shell_thickness") = 0.0,
          py::arg("progress") = py::none(),
          "First hits of parallel rays from each view direction (thesis 3.4), with CGAL's AABB tree.");
}

}  // namespace uos::bindings
