// Bindings of the surface meshers: union_mesh and blobby_mesh.
#include <cstdint>

#include "binding_support.h"
#include "uos/surface/blobby_mesh.h"
#include "uos/surface/union_mesh.h"

namespace uos::bindings {
namespace {

py::tuple mesh_arrays(const TriangleMesh& m) {
    py::array_t<double> v({py::ssize_t(m.vertices.size()), py::ssize_t(3)});
    py::array_t<std::int64_t> t({py::ssize_t(m.triangles.size()), py::ssize_t(3)});
    auto vw = v.mutable_unchecked<2>();
    auto tw = t.mutable_unchecked<2>();
    for (std::size_t i = 0; i < m.vertices.size(); ++i)
        for (int k = 0; k < 3; ++k) vw(py::ssize_t(i), k) = m.vertices[i][k];
    for (std::size_t i = 0; i < m.triangles.size(); ++i)
        for (int k = 0; k < 3; ++k) tw(py::ssize_t(i), k) = m.triangles[i][std::size_t(k)];
    return py::make_tuple(v, t);
}

}  // namespace

void bind_surface(py::module_& m) {
    m.def("union_mesh",
          [](const DoubleArray& centers, const DoubleArray& radii, double voxel_size, double adaptivity,
             const py::object& progress) {
              const SphereSet s = to_spheres(centers, radii);
              SurfaceMeshOptions o{voxel_size, adaptivity};
              const Progress p = to_progress(progress);
              return mesh_arrays(without_gil([&] { return union_mesh(s, o, p); }));
          },
          py::arg("centers"), py::arg("radii"), py::kw_only(), py::arg("voxel_size") = 0.0,
          py::arg("adaptivity") = 0.0, py::arg("progress") = py::none(),
          "(vertices (V, 3), triangles (T, 3)): the union's closed, outward surface (ParticlesToLevelSet + "
          "volumeToMesh); voxel_size 0 picks 1/200 of the diagonal.");
    m.def("blobby_mesh",
          [](const DoubleArray& centers, const DoubleArray& radii, double blend, double voxel_size, double adaptivity,
             const py::object& progress) {
              const SphereSet s = to_spheres(centers, radii);
              SurfaceMeshOptions o{voxel_size, adaptivity};
              const Progress p = to_progress(progress);
              return mesh_arrays(without_gil([&] { return blobby_mesh(s, blend, o, p); }));
          },
          py::arg("centers"), py::arg("radii"), py::arg("blend"), py::kw_only(), py::arg("voxel_size") = 0.0,
          py::arg("adaptivity") = 0.0, py::arg("progress") = py::none(),
          "(vertices, triangles): the blobby surface, each sphere a soft object of influence radius r + blend.");
}

}  // namespace uos::bindings
