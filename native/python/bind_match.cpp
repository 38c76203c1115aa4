// Bindings of the matching functions (thesis ch. 6): features, parts, matching,
// registration, shape distances and morphs.
#include <cmath>
#include <string>
#include <tuple>
#include <vector>

#include "binding_support.h"
#include "uos/match/morph.h"
#include "uos/match/registration.h"
#include "uos/match/shape_distance.h"
#include "uos/match/sphere_features.h"
#include "uos/match/sphere_matching.h"
#include "uos/match/sphere_parts.h"

namespace uos::bindings {
namespace {

MatchOptions match_options(const std::tuple<double, double, double>& weights, const std::string& alignment,
                           int iterations, bool segmentation) {
    MatchOptions o;
    o.weights = {std::get<0>(weights), std::get<1>(weights), std::get<2>(weights)};
    if (alignment == "moments") o.alignment = Alignment::Moments;
    else if (alignment == "keep") o.alignment = Alignment::KeepTransforms;
    else throw Error("alignment must be 'moments' or 'keep', got '" + alignment + "'");
    o.iterations = iterations;
    o.segmentation = segmentation;
    return o;
}

std::vector<SphereSet> to_models(const std::vector<std::pair<DoubleArray, DoubleArray>>& models) {
    std::vector<SphereSet> out;
    for (std::size_t k = 0; k < models.size(); ++k) {
        try {
            out.push_back(to_spheres(models[k].first, models[k].second));
        } catch (const Error& e) {
            throw Error("model " + std::to_string(k) + ": " + e.what());
        }
    }
    return out;
}

py::array_t<std::int64_t> pairs_array(const SphereMatch& m) {
    py::array_t<std::int64_t> a({py::ssize_t(m.pairs.size()), py::ssize_t(2)});
    auto w = a.mutable_unchecked<2>();
    for (std::size_t k = 0; k < m.pairs.size(); ++k) {
        w(py::ssize_t(k), 0) = m.pairs[k][0];
        w(py::ssize_t(k), 1) = m.pairs[k][1];
    }
    return a;
}

py::array_t<double> rotations_array(const SphereMatch& m) {
    py::array_t<double> a({py::ssize_t(m.rotation.size()), py::ssize_t(4)});
    auto w = a.mutable_unchecked<2>();
    for (std::size_t k = 0; k < m.rotation.size(); ++k) {
        const auto& q = m.rotation[k];
        w(py::ssize_t(k), 0) = q.w();
        w(py::ssize_t(k), 1) = q.x();
        w(py::ssize_t(k), 2) = q.y();
        w(py::ssize_t(k), 3) = q.z();
    }
    return a;
}

/// (K, T, ...) arrays of a morph.
py::array_t<double> key_centers(const Morph& m) {
    const py::ssize_t k = py::ssize_t(m.keys.size()), t = py::ssize_t(m.tracks());
    py::array_t<double> a({k, t, py::ssize_t(3)});
    auto w = a.mutable_unchecked<3>();
    for (py::ssize_t i = 0; i < k; ++i)
        for (py::ssize_t j = 0; j < t; ++j)
            for (int d = 0; d < 3; ++d) w(i, j, d) = m.keys[std::size_t(i)].centers(j, d);
    return a;
}

template <class Get>
py::array_t<double> per_key(const Morph& m, std::size_t count, const Get& get) {
    const py::ssize_t t = py::ssize_t(m.tracks());
    py::array_t<double> a({py::ssize_t(count), t});
    auto w = a.mutable_unchecked<2>();
    for (std::size_t i = 0; i < count; ++i)
        for (py::ssize_t j = 0; j < t; ++j) w(py::ssize_t(i), j) = get(i, std::size_t(j));
    return a;
}

template <class Get>
py::array_t<double> per_path_vector(const Morph& m, const Get& get) {
    const py::ssize_t s = py::ssize_t(m.segments()), t = py::ssize_t(m.tracks());
    py::array_t<double> a({s, t, py::ssize_t(3)});
    auto w = a.mutable_unchecked<3>();
    for (py::ssize_t i = 0; i < s; ++i)
        for (py::ssize_t j = 0; j < t; ++j) {
            const Vec3 v = get(m.paths[std::size_t(i)][std::size_t(j)]);
            for (int d = 0; d < 3; ++d) w(i, j, d) = v[d];
        }
    return a;
}

}  // namespace

void bind_match(py::module_& m) {
    using Weights = std::tuple<double, double, double>;
    const Weights unit{1.0, 1.0, 1.0};
    using Models = std::vector<std::pair<DoubleArray, DoubleArray>>;

    m.def("sphere_features",
          [](const DoubleArray& centers, const DoubleArray& radii) {
              const SphereSet s = to_spheres(centers, radii);
              const auto f = without_gil([&] { return sphere_features(s); });
              const py::ssize_t n = py::ssize_t(f.size());
              py::array_t<double> arms({n, py::ssize_t(kFeatureArms), py::ssize_t(3)});
              py::array_t<double> lengths({n, py::ssize_t(kFeatureArms)});
              py::array_t<std::int64_t> present(n);
              auto a = arms.mutable_unchecked<3>();
              auto l = lengths.mutable_unchecked<2>();
              auto p = present.mutable_unchecked<1>();
              for (py::ssize_t i = 0; i < n; ++i) {
                  p(i) = f[std::size_t(i)].present;
                  for (int k = 0; k < kFeatureArms; ++k) {
                      l(i, k) = f[std::size_t(i)].length[std::size_t(k)];
                      for (int d = 0; d < 3; ++d) a(i, k, d) = f[std::size_t(i)].arm[std::size_t(k)][d];
                  }
              }
              return py::make_tuple(arms, lengths, present);
          },
          py::arg("centers"), py::arg("radii"),
          "Per sphere (thesis 6.3.3): arms (N, 4, 3) towards its 4 largest power-diagram neighbours with "
          "length 1 + sin(arctan g) (zero for missing ones), arm lengths (N, 4), present arm count (N,).");

    m.def("feature_distance",
          [](const DoubleArray& arms_a, const DoubleArray& lengths_a, int present_a, const DoubleArray& arms_b,
             const DoubleArray& lengths_b, int present_b) {
              auto feature = [](const DoubleArray& arms, const DoubleArray& lengths, int present, const char* what) {
                  if (arms.ndim() != 2 || arms.shape(0) != kFeatureArms || arms.shape(1) != 3 || lengths.ndim() != 1 ||
                      lengths.shape(0) != kFeatureArms)
                      throw Error(std::string(what) + ": arms must be (4, 3) and lengths (4,)");
                  if (present < 0 || present > kFeatureArms)
                      throw Error(std::string(what) + ": present must be in [0, 4]");
                  SphereFeature f;
                  f.present = present;
                  auto a = arms.unchecked<2>();
                  auto l = lengths.unchecked<1>();
                  for (int k = 0; k < kFeatureArms; ++k) {
                      f.arm[std::size_t(k)] = Vec3(a(k, 0), a(k, 1), a(k, 2));
                      f.length[std::size_t(k)] = l(k);
                      const double len = f.length[std::size_t(k)], norm = f.arm[std::size_t(k)].norm();
                      if (!std::isfinite(len) || !(len >= 0) || !f.arm[std::size_t(k)].allFinite())
                          throw Error(std::string(what) + ": arm " + std::to_string(k) + " is not finite or has a negative length");
                      if (k < present && std::abs(norm - len) > 1e-9 * (1.0 + len))
                          throw Error(std::string(what) + ": arm " + std::to_string(k) + " has norm " + std::to_string(norm) +
                                      " but length " + std::to_string(len));
                  }
                  return f;
              };
              const SphereFeature fa = feature(arms_a, lengths_a, present_a, "feature a");
              const SphereFeature fb = feature(arms_b, lengths_b, present_b, "feature b");
              Eigen::Matrix3d r;
              const double d = feature_distance(fa, fb, &r);
              return py::make_tuple(d, r);
          },
          py::arg("arms_a"), py::arg("lengths_a"), py::arg("present_a"), py::arg("arms_b"), py::arg("lengths_b"),
          py::arg("present_b"),
          "Spring-energy distance between two features and the minimising rotation (3, 3).");

    m.def("segment_spheres",
          [](const DoubleArray& centers, const DoubleArray& radii, double skinny_angle, std::int64_t min_part_size) {
              if (min_part_size < 0) throw Error("segment: min_part_size must be >= 0");
              const SphereSet s = to_spheres(centers, radii);
              PartOptions o;
              o.skinny_angle_degrees = skinny_angle;
              o.min_part_size = std::uint32_t(min_part_size);
              const SphereParts parts = without_gil([&] { return segment_spheres(s, o); });
              std::vector<std::int64_t> labels(parts.part.begin(), parts.part.end());
              return py::array_t<std::int64_t>(py::ssize_t(labels.size()), labels.data());
          },
          py::arg("centers"), py::arg("radii"), py::kw_only(), py::arg("skinny_angle") = 150.0,
          py::arg("min_part_size") = 3, "Part label of every sphere (thesis 6.3.2).");

    py::class_<SphereMatch>(m, "SphereMatch", "The correspondence between the spheres of A and B.")
        .def_property_readonly("pairs", &pairs_array)
        .def_property_readonly("cost", [](const SphereMatch& s) {
            return py::array_t<double>(py::ssize_t(s.cost.size()), s.cost.data());
        })
        .def_property_readonly("rotations", &rotations_array)
        .def_readonly("optimal_pairs", &SphereMatch::optimal_pairs)
        .def_readonly("optimal_cost", &SphereMatch::optimal_cost)
        .def_readonly("shape_distance", &SphereMatch::shape_distance)
        .def_readonly("alignment", &SphereMatch::alignment)
        .def_readonly("iterations", &SphereMatch::iterations)
        .def("__len__", [](const SphereMatch& s) { return s.pairs.size(); });

    m.def("match_spheres",
          [](const DoubleArray& ac, const DoubleArray& ar, const DoubleArray& bc, const DoubleArray& br,
             const Weights& weights, const std::string& alignment, int iterations, bool segmentation) {
              const SphereSet a = to_spheres(ac, ar), b = to_spheres(bc, br);
              const MatchOptions o = match_options(weights, alignment, iterations, segmentation);
              return without_gil([&] { return match_spheres(a, b, o); });
          },
          py::arg("a_centers"), py::arg("a_radii"), py::arg("b_centers"), py::arg("b_radii"), py::kw_only(),
          py::arg("weights") = unit, py::arg("alignment") = "moments", py::arg("iterations") = 0,
          py::arg("segmentation") = false,
          "Exact optimal matching of the spheres of A and B under the normalised sphere distance (thesis 6.3).");

    py::class_<Registration>(m, "Registration", "A transform taking A onto B.")
        .def_readonly("matrix", &Registration::transform)
        .def_readonly("iterations", &Registration::iterations)
        .def_readonly("rms", &Registration::rms)
        .def_readonly("converged", &Registration::converged)
        .def_property_readonly("shape_distance", [](const Registration& r) { return r.match.shape_distance; })
        .def_readonly("match", &Registration::match);

    m.def("register_spheres",
          [](const DoubleArray& ac, const DoubleArray& ar, const DoubleArray& bc, const DoubleArray& br,
             const std::string& kind, const Weights& weights, const std::string& alignment, int max_iterations,
             double trim, bool segmentation) {
              const SphereSet a = to_spheres(ac, ar), b = to_spheres(bc, br);
              RegistrationOptions o;
              if (kind == "rigid") o.kind = TransformKind::Rigid;
              else if (kind == "similarity") o.kind = TransformKind::Similarity;
              else if (kind == "affine") o.kind = TransformKind::Affine;
              else throw Error("kind must be 'rigid', 'similarity' or 'affine', got '" + kind + "'");
              o.match = match_options(weights, alignment, 0, segmentation);
              o.max_iterations = max_iterations;
              o.trim = trim;
              return without_gil([&] { return register_spheres(a, b, o); });
          },
          py::arg("a_centers"), py::arg("a_radii"), py::arg("b_centers"), py::arg("b_radii"), py::kw_only(),
          py::arg("kind") = "similarity", py::arg("weights") = Weights{1.0, 0.0, 0.0}, py::arg("alignment") = "moments",
          py::arg("max_iterations") = 20, py::arg("trim") = 0.5, py::arg("segmentation") = false,
          "Least-squares transform taking A onto B from matched spheres, iterated (thesis 6.4.1): start from the "
          "moments alignment, then match and fit to the closest `trim` of the pairs until it settles.");

    m.def("shape_distance",
          [](const DoubleArray& ac, const DoubleArray& ar, const DoubleArray& bc, const DoubleArray& br,
             const Weights& weights, const std::string& alignment, int iterations, bool segmentation) {
              const SphereSet a = to_spheres(ac, ar), b = to_spheres(bc, br);
              const MatchOptions o = match_options(weights, alignment, iterations, segmentation);
              return without_gil([&] { return shape_distance(a, b, o); });
          },
          py::arg("a_centers"), py::arg("a_radii"), py::arg("b_centers"), py::arg("b_radii"), py::kw_only(),
          py::arg("weights") = unit, py::arg("alignment") = "moments", py::arg("iterations") = 0,
          py::arg("segmentation") = false, "Normalised shape distance (thesis 6.4.2), in [0, 3].");

    m.def("distance_matrix",
          [](const Models& models, const Weights& weights, const std::string& alignment, int iterations,
             bool segmentation, const py::object& progress) {
              const std::vector<SphereSet> sets = to_models(models);
              const MatchOptions o = match_options(weights, alignment, iterations, segmentation);
              const Progress p = to_progress(progress);
              return without_gil([&] { return distance_matrix(sets, o, p); });
          },
          py::arg("models"), py::kw_only(), py::arg("weights") = unit, py::arg("alignment") = "moments",
          py::arg("iterations") = 0, py::arg("segmentation") = false, py::arg("progress") = py::none(),
          "(M, M) symmetric shape distances of (centers, radii) models, zero diagonal.");

    py::class_<Morph>(m, "Morph", "Tracks through K key models: track j is one sphere of every key.")
        .def_property_readonly("key_centers", &key_centers)
        .def_property_readonly("key_radii", [](const Morph& mo) {
            return per_key(mo, mo.keys.size(), [&](std::size_t k, std::size_t j) { return mo.keys[k].radii[Eigen::Index(j)]; });
        })
        .def_property_readonly("path_center", [](const Morph& mo) {
            return per_path_vector(mo, [](const MorphPath& p) { return p.center; });
        })
        .def_property_readonly("path_axis", [](const Morph& mo) {
            return per_path_vector(mo, [](const MorphPath& p) { return p.axis; });
        })
        .def_property_readonly("path_angle", [](const Morph& mo) {
            return per_key(mo, mo.segments(), [&](std::size_t s, std::size_t j) { return mo.paths[s][j].angle; });
        })
        .def_property_readonly("path_pitch", [](const Morph& mo) {
            return per_key(mo, mo.segments(), [&](std::size_t s, std::size_t j) { return mo.paths[s][j].pitch; });
        })
        .def_property_readonly("shape_distance", [](const Morph& mo) {
            return py::array_t<double>(py::ssize_t(mo.shape_distance.size()), mo.shape_distance.data());
        })
        .def("interpolate",
             [](const Morph& mo, double factor) {
                 SphereSet s = interpolate_morph(mo, factor);
                 return py::make_tuple(s.centers, s.radii);
             },
             py::arg("factor"), "(centers (T, 3), radii (T,)) at factor in [0, 1] over the whole chain.")
        .def("__len__", [](const Morph& mo) { return mo.tracks(); });

    m.def("build_morph",
          [](const Models& models, const std::string& path, const Weights& weights, const std::string& alignment,
             int iterations, bool segmentation, const py::object& progress) {
              const std::vector<SphereSet> sets = to_models(models);
              MorphOptions o;
              o.match = match_options(weights, alignment, iterations, segmentation);
              if (path == "straight") o.path = MorphPathKind::Straight;
              else if (path == "arc") o.path = MorphPathKind::Arc;
              else throw Error("path must be 'straight' or 'arc', got '" + path + "'");
              const Progress p = to_progress(progress);
              return without_gil([&] { return build_morph(sets, o, p); });
          },
          py::arg("models"), py::kw_only(), py::arg("path") = "straight", py::arg("weights") = unit,
          py::arg("alignment") = "moments", py::arg("iterations") = 0, py::arg("segmentation") = false,
          py::arg("progress") = py::none(),
          "Match consecutive models and chain the matches into tracks (thesis 6.4.4).");
}

}  // namespace uos::bindings
