// The Python module `uos`: a thin layer over the library. Arrays in, arrays out, the GIL
// released while the library computes, C++ errors raised as uos.UosError.
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <openvdb/tools/MeshToVolume.h>

#include <cmath>
#include <limits>
#include <thread>

#include "binding_support.h"
#include "uos/convert/conversion_route.h"
#include "uos/convert/convert.h"
#include "uos/convert/fit_spheres.h"
#include "uos/core/error.h"
#include "uos/io/mesh_io.h"
#include "uos/core/mesh_to_level_set.h"
#include "uos/core/mesh_topology.h"
#include "uos/core/output_path.h"
#include "uos/measure/radius_histogram.h"
#include "uos/simplify/redundant_spheres.h"
#include "uos/simplify/simplify.h"
#include "uos/simplify/simplify_sphericity.h"
#include "uos/io/sphere_io.h"
#include "uos/measure/surface_distance.h"
#include "uos/core/thread_limit.h"
#include "uos/measure/union_measures.h"
#include "uos/measure/volume_overlap.h"
#include "uos/core/volume_grid.h"
#include "uos/core/version.h"

namespace py = pybind11;
using namespace uos;
using namespace uos::bindings;

namespace {



InsideRule to_rule(const std::string& s) {
    if (s == "below") return InsideRule::Below;
    if (s == "above") return InsideRule::Above;
    throw Error("inside must be 'below' or 'above', got '" + s + "'");
}


struct PyResult {
    ConvertResult r;
};

/// SimplifyResult of the .pyi: a simplification or a fit.
struct PySimplified {
    SphereSet spheres;
    std::vector<std::int64_t> cluster;
    double sigma = 0, error_bound = 0, hausdorff = std::nan(""), mean_distance = std::nan("");
    std::size_t redundant_removed = 0;
    // A fit's cover of the mesh's solid (FitResult); nan / False for a simplification.
    double worst_gap = std::nan(""), worst_protrusion = std::nan("");
    bool cover_certified = false;
};

ConvertOptions options_for(double min_radius, bool keep) {
    ConvertOptions o;
    o.min_radius = min_radius;
    o.keep_boundary_points = keep;
    return o;
}

}  // namespace

PYBIND11_MODULE(uos, m) {
    m.doc() = "Union of spheres: convert meshes and volumes into sets of spheres (Ranjan 1996).";
    m.attr("__version__") = uos::version();
    init_openvdb();

    static py::exception<Error> uos_error(m, "UosError", PyExc_RuntimeError);
    static py::exception<Cancelled> cancelled(m, "Cancelled", uos_error.ptr());
    py::register_exception_translator([](std::exception_ptr p) {
        try {
            if (p) std::rethrow_exception(p);
        } catch (const Cancelled& e) {
            PyErr_SetString(cancelled.ptr(), e.what());
        } catch (const Error& e) {
            PyErr_SetString(uos_error.ptr(), e.what());
        } catch (const openvdb::Exception& e) {
            PyErr_SetString(uos_error.ptr(), e.what());
        } catch (const std::bad_alloc&) {
            PyErr_SetString(uos_error.ptr(), "out of memory: use a larger voxel size");
        } catch (const std::length_error&) {
            PyErr_SetString(uos_error.ptr(),
                            "the work would need more memory than can be addressed: use a larger voxel size or "
                            "check the input's counts and coordinates");
        }
    });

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

    bind_scans(m);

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

    py::class_<PySimplified>(m, "SimplifyResult", "A simplified sphere set and what it guarantees.")
        .def_property_readonly("centers", [](const PySimplified& p) { return p.spheres.centers; })
        .def_property_readonly("radii", [](const PySimplified& p) { return p.spheres.radii; })
        .def_property_readonly("cluster", [](const PySimplified& p) {
            return py::array_t<std::int64_t>(py::ssize_t(p.cluster.size()), p.cluster.data());
        })
        .def_readonly("sigma", &PySimplified::sigma)
        .def_readonly("error_bound", &PySimplified::error_bound)
        .def_readonly("redundant_removed", &PySimplified::redundant_removed)
        .def_readonly("hausdorff", &PySimplified::hausdorff)
        .def_readonly("mean_distance", &PySimplified::mean_distance)
        .def_readonly("worst_gap", &PySimplified::worst_gap)
        .def_readonly("worst_protrusion", &PySimplified::worst_protrusion)
        .def_readonly("cover_certified", &PySimplified::cover_certified)
        .def("__len__", [](const PySimplified& p) { return p.spheres.size(); });

    m.def("simplify",
          [](const DoubleArray& centers, const DoubleArray& radii, const py::object& sphericity,
             const py::object& tolerance, const py::object& count, bool remove_redundant, const py::object& progress) {
              const int given = int(!sphericity.is_none()) + int(!tolerance.is_none()) + int(!count.is_none());
              if (given != 1) throw Error("simplify: give exactly one of sphericity, tolerance or count");
              SimplifyOptions o;
              o.remove_redundant = remove_redundant;
              if (!sphericity.is_none()) { o.mode = SimplifyMode::Sphericity; o.value = sphericity.cast<double>(); }
              if (!tolerance.is_none()) { o.mode = SimplifyMode::Tolerance; o.value = tolerance.cast<double>(); }
              if (!count.is_none()) { o.mode = SimplifyMode::Count; o.value = count.cast<double>(); }
              const SphereSet s = to_spheres(centers, radii);
              const Progress p = to_progress(progress);
              SimplifyResult r = without_gil([&] { return simplify_spheres(s, o, p); });
              PySimplified out;
              out.spheres = std::move(r.spheres);
              out.cluster.assign(r.cluster.begin(), r.cluster.end());
              out.sigma = r.sigma;
              out.error_bound = r.error_bound;
              out.redundant_removed = r.redundant_removed;
              return out;
          },
          py::arg("centers"), py::arg("radii"), py::kw_only(), py::arg("sphericity") = py::none(),
          py::arg("tolerance") = py::none(), py::arg("count") = py::none(), py::arg("remove_redundant") = true,
          py::arg("progress") = py::none(),
          "Sphericity clustering (thesis 4.2.2) by a sphericity, an absolute tolerance or a target count, then "
          "removal of redundant spheres (4.2.3). The result's union contains the input's.");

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

    m.def("cluster_by_sphericity",
          [](const DoubleArray& centers, const DoubleArray& radii, double sphericity, const py::object& progress) {
              const SphereSet s = to_spheres(centers, radii);
              const Progress p = to_progress(progress);
              ClusterResult r = without_gil([&] { return cluster_by_sphericity(s, sphericity, p); });
              py::array_t<std::uint32_t> cluster(py::ssize_t(r.cluster.size()), r.cluster.data());
              return py::make_tuple(r.spheres.centers, r.spheres.radii, cluster, r.added_error_bound);
          },
          py::arg("centers"), py::arg("radii"), py::kw_only(), py::arg("sphericity"),
          py::arg("progress") = py::none(),
          "Sphericity clustering (thesis 4.2.2): (centers, radii, cluster of each input, added error bound).");

    m.def("redundant_spheres",
          [](const DoubleArray& centers, const DoubleArray& radii) {
              const SphereSet s = to_spheres(centers, radii);
              const auto r = without_gil([&] { return find_redundant_spheres(s); });
              std::vector<std::int64_t> idx(r.begin(), r.end());
              return py::array_t<std::int64_t>(py::ssize_t(idx.size()), idx.data());
          },
          py::arg("centers"), py::arg("radii"), "Indices (ascending) of the spheres that add no volume (thesis 4.2.3).");

    py::class_<UnionMeasures>(m, "UnionMeasures", "Volume, area and moments of a union of spheres.")
        .def_readonly("volume", &UnionMeasures::volume)
        .def_readonly("area", &UnionMeasures::area)
        .def_property_readonly("centroid", [](const UnionMeasures& u) { return Eigen::Vector3d(u.centroid); })
        .def_property_readonly("inertia", [](const UnionMeasures& u) { return Eigen::Matrix3d(u.inertia); })
        .def_readonly("relative_accuracy", &UnionMeasures::relative_accuracy);

    m.def("measure_union",
          [](const DoubleArray& centers, const DoubleArray& radii, double relative_accuracy, const py::object& progress) {
              const SphereSet s = to_spheres(centers, radii);
              const Progress p = to_progress(progress);
              return without_gil([&] { return measure_union(s, relative_accuracy, p); });
          },
          py::arg("centers"), py::arg("radii"), py::kw_only(), py::arg("relative_accuracy") = 1e-4,
          py::arg("progress") = py::none(), "Volume, area, centre of mass and inertia tensor of the union.");

    py::class_<SurfaceDistance>(m, "SurfaceDistance", "Distances between a union's surface and a mesh surface.")
        .def_readonly("hausdorff", &SurfaceDistance::hausdorff)
        .def_readonly("mean", &SurfaceDistance::mean)
        .def_readonly("union_to_mesh", &SurfaceDistance::union_to_mesh)
        .def_readonly("mesh_to_union", &SurfaceDistance::mesh_to_union)
        .def_readonly("accuracy", &SurfaceDistance::accuracy)
        .def_property_readonly("far_spheres", [](const SurfaceDistance& d) {
            return py::array_t<std::uint32_t>(py::ssize_t(d.far_spheres.size()), d.far_spheres.data());
        });

    m.def("surface_distance",
          [](const DoubleArray& centers, const DoubleArray& radii, const DoubleArray& vertices,
             const IndexArray& triangles, double spacing, double far_distance) {
              const SphereSet s = to_spheres(centers, radii);
              const TriangleMesh mesh = to_mesh(vertices, triangles);
              return without_gil([&] { return union_mesh_distance(s, mesh, spacing, 0.0, far_distance); });
          },
          py::arg("centers"), py::arg("radii"), py::arg("vertices"), py::arg("triangles"), py::kw_only(),
          py::arg("spacing") = 0.0, py::arg("far_distance") = 0.0,
          "Two-sided Hausdorff and mean distance between the union's surface and a mesh (sampled at `spacing`; "
          "0 = 1/500 of the mesh's bounding-box diagonal, coarser for dense sets: see .accuracy). With "
          "far_distance > 0, .far_spheres lists the spheres whose surface reaches farther than that from the mesh.");

    py::class_<VolumeOverlap>(m, "VolumeOverlap", "Volumes of a mesh's solid, a union and their intersection.")
        .def_readonly("mesh_volume", &VolumeOverlap::mesh_volume)
        .def_readonly("union_volume", &VolumeOverlap::union_volume)
        .def_readonly("intersection", &VolumeOverlap::intersection)
        .def_readonly("iou", &VolumeOverlap::iou)
        .def_readonly("accuracy", &VolumeOverlap::accuracy);

    m.def("volume_overlap",
          [](const DoubleArray& centers, const DoubleArray& radii, const DoubleArray& vertices,
             const IndexArray& triangles, double cell_size) {
              const SphereSet s = to_spheres(centers, radii);
              const TriangleMesh mesh = to_mesh(vertices, triangles);
              return without_gil([&] { return union_mesh_overlap(s, mesh, cell_size); });
          },
          py::arg("centers"), py::arg("radii"), py::arg("vertices"), py::arg("triangles"), py::kw_only(),
          py::arg("cell_size") = 0.0,
          "Volume IoU of the union and the closed mesh's solid, on a grid (0 = 1/256 of the bounds).");

    m.def("read_mesh",
          [](const std::string& path) {
              TriangleMesh mesh = without_gil([&] { return read_mesh(path); });
              py::array_t<std::uint32_t> tris({static_cast<py::ssize_t>(mesh.triangles.size()), py::ssize_t(3)});
              auto w = tris.mutable_unchecked<2>();
              for (std::size_t i = 0; i < mesh.triangles.size(); ++i)
                  for (int k = 0; k < 3; ++k) w(py::ssize_t(i), k) = mesh.triangles[i][std::size_t(k)];
              return py::make_tuple(points_array(mesh.vertices), tris);
          },
          py::arg("path"),
          "Read a mesh file (.obj .off .ply .stl; .gltf .glb .fbx .dae .3ds through Assimp, node transforms and "
          "units applied, meshes merged) as (vertices (V,3), triangles (T,3)).");
    m.def("mesh_file_extensions", &mesh_file_extensions, "The extensions read_mesh reads (lower case, with the dot).");
    m.def("set_thread_limit", &set_thread_limit, py::arg("count"),
          "Let the library use at most count threads in this process (0: no limit, one per CPU).");
    m.def("thread_limit", &thread_limit, "The threads the library may use now.");

    m.def("read_spheres",
          [](const std::string& path) {
              SphereSet s = without_gil([&] { return read_spheres(path); });
              return py::make_tuple(s.centers, s.radii);
          },
          py::arg("path"), "Read a sphere PLY (ascii or binary) as (centers (N,3), radii (N,)).");

    m.def("write_spheres",
          [](const std::string& path, const DoubleArray& centers, const DoubleArray& radii, bool ascii) {
              const auto c = to_points(centers, "centers");
              if (radii.ndim() != 1 || radii.shape(0) != static_cast<py::ssize_t>(c.size()))
                  throw Error("radii must be a (N,) array matching centers");
              std::vector<double> r(radii.data(), radii.data() + radii.shape(0));
              SphereSet s = make_sphere_set(c, r);
              without_gil([&] { write_spheres(path, s, ascii); return 0; });
          },
          py::arg("path"), py::arg("centers"), py::arg("radii"), py::kw_only(), py::arg("ascii") = false,
          "Write a sphere PLY: float x, y, z, radius per vertex (binary little-endian by default).");

    m.def("vdb_grids", &list_vdb_grids, py::arg("path"), py::call_guard<py::gil_scoped_release>(),
          "(name, type) of every grid in a .vdb file.");

    m.def("mesh_to_vdb",
          [](const std::string& path, const DoubleArray& vertices, const IndexArray& triangles,
             double voxel_size, const std::string& grid_name) {
              check_output_path(path, OutputKind::Volume);  // before the work
              TriangleMesh mesh = to_mesh(vertices, triangles);
              without_gil([&] {
                  validate_mesh(mesh, "mesh");
                  auto grid = mesh_to_level_set(mesh, voxel_size);
                  grid->setName(grid_name);
                  write_vdb_grid(path, grid);
                  return 0;
              });
          },
          py::arg("path"), py::arg("vertices"), py::arg("triangles"), py::kw_only(), py::arg("voxel_size"),
          py::arg("grid") = "surface", "Write the narrow-band level set of a mesh to a .vdb file.");

    m.def("dense_to_vdb",
          [](const std::string& path, const FloatArray& values, double voxel_size, std::array<double, 3> origin,
             const std::string& grid_name, float background, bool level_set) {
              check_output_path(path, OutputKind::Volume);  // before the work
              if (values.ndim() != 3) throw Error("values must be an (nx, ny, nz) array");
              auto grid = grid_from_dense(values.data(), int(values.shape(0)), int(values.shape(1)),
                                          int(values.shape(2)), voxel_size, origin.data(), background);
              grid->setName(grid_name);
              grid->setGridClass(level_set ? openvdb::GRID_LEVEL_SET : openvdb::GRID_FOG_VOLUME);
              without_gil([&] {
                  write_vdb_grid(path, grid);
                  return 0;
              });
          },
          py::arg("path"), py::arg("values"), py::kw_only(), py::arg("voxel_size") = 1.0,
          py::arg("origin") = std::array<double, 3>{0, 0, 0}, py::arg("grid") = "density",
          py::arg("background") = 0.0f, py::arg("level_set") = false,
          "Write a dense array as a .vdb grid (fog unless level_set).");

    m.def("radius_histogram",
          [](const DoubleArray& radii, int bins) {
              Eigen::VectorXd r = Eigen::Map<const Eigen::VectorXd>(radii.data(), radii.size());
              auto h = radius_histogram(r, bins);
              return py::make_tuple(py::array_t<double>(py::ssize_t(h.edges.size()), h.edges.data()),
                                    py::array_t<std::uint64_t>(py::ssize_t(h.counts.size()), h.counts.data()));
          },
          py::arg("radii"), py::arg("bins") = 32, "(edges (bins+1,), counts (bins,)) of the radii.");

    m.def("mesh_topology",
          [](const DoubleArray& vertices, const IndexArray& triangles) {
              TriangleMesh mesh = to_mesh(vertices, triangles);
              MeshTopology t = without_gil([&] { return mesh_topology(mesh); });
              py::dict d;
              d["closed"] = t.closed;
              d["components"] = t.components;
              d["border_edges"] = t.border_edges;
              d["is_polygon_mesh"] = t.is_polygon_mesh;
              return d;
          },
          py::arg("vertices"), py::arg("triangles"),
          "{'closed', 'components', 'border_edges', 'is_polygon_mesh'} of a triangle soup.");

    bind_matching(m);
    bind_surfaces(m);
    bind_robots(m);
}
