// Bindings of the simplify stage (uos/simplify/): the simplification modes, sphericity
// clustering and redundant spheres.
#include <cmath>
#include <limits>

#include "binding_support.h"
#include "uos/simplify/redundant_spheres.h"
#include "uos/simplify/simplify.h"
#include "uos/simplify/simplify_sphericity.h"

namespace uos::bindings {
void bind_simplify(py::module_& m) {
    // Also the budget fit's result (bind_convert.cpp), so registered before it.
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
}

}  // namespace uos::bindings
