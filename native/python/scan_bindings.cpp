// Bindings of the range-scan route's inputs: RangeScan, view directions, ray casting of a
// mesh and point-cloud PLY files.
#include <pybind11/stl.h>

#include <optional>

#include "binding_support.h"
#include "uos/io/point_cloud_io.h"
#include "uos/core/range_scan.h"
#include "uos/convert/ray_cast_sampling.h"

namespace uos::bindings {
namespace {

RangeScan make_scan(const DoubleArray& points, const std::optional<DoubleArray>& directions,
                    const std::optional<std::array<double, 3>>& scanner, const std::optional<IndexArray>& view,
                    const std::optional<DoubleArray>& view_dirs, double spacing) {
    RangeScan s;
    s.points = to_points(points, "points");
    s.spacing = spacing;
    if (scanner) {
        if (directions || view || view_dirs)
            throw Error("give either scanner or directions (with view and view_directions), not both");
        ScanView v;
        v.has_position = true;
        v.position = Vec3((*scanner)[0], (*scanner)[1], (*scanner)[2]);
        s.views.push_back(v);
        s.view.assign(s.points.size(), 0);
        s.directions.assign(s.points.size(), Vec3::Zero());  // set by validate_scan
    } else {
        if (!directions) throw Error("a scan needs directions (N, 3) or a scanner position");
        s.directions = to_points(*directions, "directions");
        if (view || view_dirs) {
            if (!view || !view_dirs) throw Error("view and view_directions go together");
            if (view->ndim() != 1) throw Error("view must be an (N,) integer array");
            auto r = view->unchecked<1>();
            for (py::ssize_t i = 0; i < view->shape(0); ++i) {
                if (r(i) < -1 || r(i) > std::numeric_limits<std::int32_t>::max())
                    throw Error("view " + std::to_string(i) + " is out of range");
                s.view.push_back(static_cast<std::int32_t>(r(i)));
            }
            for (const auto& d : to_points(*view_dirs, "view_directions")) {
                ScanView v;
                v.direction = d;
                s.views.push_back(v);
            }
        }
    }
    validate_scan(s, "scan");
    return s;
}

py::array_t<double> view_array(const RangeScan& s, bool positions) {
    std::vector<Vec3> out;
    for (const auto& v : s.views)
        out.push_back(positions ? (v.has_position ? v.position : Vec3::Zero())
                                : (v.has_position ? Vec3::Zero() : v.direction));
    return points_array(out);
}

}  // namespace

void bind_scans(py::module_& m) {
    py::class_<RangeScan>(m, "RangeScan", "Boundary points with the direction each was seen from (thesis 3.3).")
        .def(py::init(&make_scan), py::arg("points"), py::arg("directions") = py::none(), py::kw_only(),
             py::arg("scanner") = py::none(), py::arg("view") = py::none(),
             py::arg("view_directions") = py::none(), py::arg("spacing") = 0.0)
        .def_property_readonly("points", [](const RangeScan& s) { return points_array(s.points); })
        .def_property_readonly("directions", [](const RangeScan& s) { return points_array(s.directions); })
        .def_property_readonly("view", [](const RangeScan& s) {
            return py::array_t<std::int32_t>(py::ssize_t(s.view.size()), s.view.data());
        })
        .def_property_readonly("view_directions", [](const RangeScan& s) { return view_array(s, false); })
        .def_property_readonly("view_positions", [](const RangeScan& s) { return view_array(s, true); })
        .def_property_readonly("view_has_position", [](const RangeScan& s) {
            py::array_t<bool> a(py::ssize_t(s.views.size()));
            for (std::size_t k = 0; k < s.views.size(); ++k) a.mutable_at(py::ssize_t(k)) = s.views[k].has_position;
            return a;
        })
        .def_readonly("spacing", &RangeScan::spacing)
        .def("__len__", &RangeScan::size)
        .def("__repr__", [](const RangeScan& s) {
            return "<uos.RangeScan " + std::to_string(s.size()) + " points, " + std::to_string(s.views.size()) +
                   " views>";
        });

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

    m.def("read_point_cloud", &read_point_cloud, py::arg("path"), py::call_guard<py::gil_scoped_release>(),
          "A point-cloud PLY: x y z with nx ny nz, view_x view_y view_z, or a "
          "'comment scanner_position X Y Z' header line; 'comment scan_spacing D' gives delta.");
    m.def("write_point_cloud", &write_point_cloud, py::arg("path"), py::arg("scan"), py::kw_only(),
          py::arg("ascii") = false, py::call_guard<py::gil_scoped_release>(),
          "Write a scan as a point-cloud PLY (temporary file, then rename).");
    m.def("is_point_cloud_ply", &is_point_cloud_ply, py::arg("path"), py::call_guard<py::gil_scoped_release>(),
          "True for a PLY with vertices but no faces and no radius property.");
}

}  // namespace uos::bindings
