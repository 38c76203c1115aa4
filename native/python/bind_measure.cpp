// Bindings of the measure stage (uos/measure/): union measures, surface distance, volume
// overlap and radius histograms.
#include <cmath>
#include <limits>

#include "binding_support.h"
#include "uos/measure/radius_histogram.h"
#include "uos/measure/surface_distance.h"
#include "uos/measure/union_measures.h"
#include "uos/measure/volume_overlap.h"

namespace uos::bindings {
void bind_measure(py::module_& m) {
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
    m.def("radius_histogram",
          [](const DoubleArray& radii, int bins) {
              Eigen::VectorXd r = Eigen::Map<const Eigen::VectorXd>(radii.data(), radii.size());
              auto h = radius_histogram(r, bins);
              return py::make_tuple(py::array_t<double>(py::ssize_t(h.edges.size()), h.edges.data()),
                                    py::array_t<std::uint64_t>(py::ssize_t(h.counts.size()), h.counts.data()));
          },
          py::arg("radii"), py::arg("bins") = 32, "(edges (bins+1,), counts (bins,)) of the radii.");
}

}  // namespace uos::bindings
