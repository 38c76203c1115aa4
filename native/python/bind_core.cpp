// Bindings of the core stage (uos/core/): range scans (RangeScan), threads, .vdb grids and
// mesh topology.
#include <openvdb/openvdb.h>

#include <optional>

#include "binding_support.h"
#include "uos/core/mesh_to_level_set.h"
#include "uos/core/mesh_topology.h"
#include "uos/core/output_path.h"
#include "uos/core/range_scan.h"
#include "uos/core/thread_limit.h"
#include "uos/core/volume_grid.h"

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

void bind_core(py::module_& m) {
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

    m.def("set_thread_limit", &set_thread_limit, py::arg("count"),
          "Let the library use at most count threads in this process (0: no limit, one per CPU).");
    m.def("thread_limit", &thread_limit, "The threads the library may use now.");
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
}

}  // namespace uos::bindings
