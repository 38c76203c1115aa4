// Helpers shared by the binding files of the `uos` module: numpy arrays to library types,
// Python progress callbacks, and running library code without the GIL.
#pragma once
// Every binding file includes the same type casters (pybind11: a type converted with
// different casters in different translation units is an ODR violation).
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "uos/core/error.h"
#include "uos/core/progress.h"
#include "uos/core/sphere_set.h"
#include "uos/core/triangle_mesh.h"

namespace uos::bindings {

namespace py = pybind11;

using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;
/// Indices from Python (triangle corners, view numbers): an integer array, or floats that
/// are whole numbers. Its caster refuses what forcecast would quietly turn into indices:
/// fractions (truncated), NaN (INT64_MIN), booleans, complex numbers (their imaginary part
/// dropped), strings and objects.
struct IndexArray : py::array_t<std::int64_t, py::array::c_style | py::array::forcecast> {
    using Base = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>;
    IndexArray() = default;
    explicit IndexArray(Base a) : Base(std::move(a)) {}
};
using FloatArray = py::array_t<float, py::array::c_style | py::array::forcecast>;

inline std::vector<Vec3> to_points(const DoubleArray& a, const char* what) {
    if (a.ndim() != 2 || a.shape(1) != 3)
        throw Error(std::string(what) + " must be an (N, 3) array");
    std::vector<Vec3> out(static_cast<std::size_t>(a.shape(0)));
    auto r = a.unchecked<2>();
    for (py::ssize_t i = 0; i < a.shape(0); ++i) out[std::size_t(i)] = Vec3(r(i, 0), r(i, 1), r(i, 2));
    return out;
}

/// (N, 3) centres and (N,) radii as a SphereSet (validated by the library later).
inline SphereSet to_spheres(const DoubleArray& centers, const DoubleArray& radii) {
    const auto c = to_points(centers, "centers");
    if (radii.ndim() != 1 || radii.shape(0) != static_cast<py::ssize_t>(c.size()))
        throw Error("radii must be a (N,) array matching centers");
    return make_sphere_set(c, std::vector<double>(radii.data(), radii.data() + radii.shape(0)));
}

/// (V, 3) vertices and (T, 3) indices as a mesh; indices are checked here.
inline TriangleMesh to_mesh(const DoubleArray& vertices, const IndexArray& triangles) {
    TriangleMesh m;
    m.vertices = to_points(vertices, "vertices");
    if (triangles.ndim() != 2 || triangles.shape(1) != 3) throw Error("triangles must be an (T, 3) integer array");
    auto t = triangles.unchecked<2>();
    m.triangles.resize(static_cast<std::size_t>(triangles.shape(0)));
    for (py::ssize_t i = 0; i < triangles.shape(0); ++i)
        for (int k = 0; k < 3; ++k) {
            const auto v = t(i, k);
            if (v < 0 || v >= static_cast<std::int64_t>(m.vertices.size()))
                throw Error("triangle " + std::to_string(i) + " uses vertex " + std::to_string(v) +
                            " but there are only " + std::to_string(m.vertices.size()));
            m.triangles[std::size_t(i)][std::size_t(k)] = static_cast<std::uint32_t>(v);
        }
    return m;
}

/// Points as an (N, 3) array.
inline py::array_t<double> points_array(const std::vector<Vec3>& pts) {
    py::array_t<double> a({static_cast<py::ssize_t>(pts.size()), py::ssize_t(3)});
    auto w = a.mutable_unchecked<2>();
    for (std::size_t i = 0; i < pts.size(); ++i)
        for (int k = 0; k < 3; ++k) w(py::ssize_t(i), k) = pts[i][k];
    return a;
}

/// Progress from Python: called only on the thread that entered the module, with the GIL.
inline Progress to_progress(const py::object& callback) {
    if (callback.is_none()) return {};
    const auto owner = std::this_thread::get_id();
    auto fn = std::make_shared<py::object>(callback);
    return Progress([fn, owner](const std::string& stage, double fraction) {
        if (std::this_thread::get_id() != owner) return true;
        py::gil_scoped_acquire gil;
        py::object r = (*fn)(stage, fraction);
        if (r.is_none()) return true;
        const int truth = PyObject_IsTrue(r.ptr());
        if (truth < 0) throw py::error_already_set();
        return truth == 1;
    });
}

/// Runs @p f without the GIL; Python errors raised inside a callback come back out.
template <typename F>
auto without_gil(F&& f) {
    py::gil_scoped_release release;
    return f();
}

/// SimplifyResult of the .pyi: a simplification (bind_simplify.cpp) or a budget fit
/// (bind_convert.cpp); a fit's cover figures (FitResult) are nan / False for a simplification.
struct PySimplified {
    SphereSet spheres;
    std::vector<std::int64_t> cluster;
    double sigma = 0, error_bound = 0, hausdorff = std::nan(""), mean_distance = std::nan("");
    std::size_t redundant_removed = 0;
    double worst_gap = std::nan(""), worst_protrusion = std::nan("");
    bool cover_certified = false;
};

/// One registration function per stage of the library (bind_<stage>.cpp), called by
/// uos_module.cpp in the order that registers every type before a function returns it.
void bind_core(py::module_& m);
void bind_io(py::module_& m);
void bind_surface(py::module_& m);
void bind_measure(py::module_& m);
void bind_simplify(py::module_& m);
void bind_convert(py::module_& m);
void bind_match(py::module_& m);

}  // namespace uos::bindings

namespace pybind11::detail {

template <>
struct type_caster<uos::bindings::IndexArray> {
    PYBIND11_TYPE_CASTER(uos::bindings::IndexArray, const_name("numpy.ndarray[numpy.int64]"));

    bool load(handle src, bool convert) {
        using uos::bindings::IndexArray;
        if (!convert && !IndexArray::Base::check_(src)) return false;
        array a = array::ensure(src);
        if (!a) return false;
        const char kind = a.dtype().kind();
        if (kind == 'f') {  // whole floats are indices (a float buffer from Blender, say)
            const auto f = array_t<double, array::c_style | array::forcecast>::ensure(a);
            const double* d = f.data();
            for (ssize_t i = 0; i < f.size(); ++i)
                if (!std::isfinite(d[i]) || d[i] != std::floor(d[i]))
                    throw value_error("indices must be whole numbers, got " + std::string(str(repr(float_(d[i])))) +
                                      " at position " + std::to_string(i));
        } else if (kind != 'i' && kind != 'u') {
            throw type_error(std::string("indices must be an integer array, got dtype ") +
                             std::string(str(a.dtype())));
        }
        auto converted = IndexArray::Base::ensure(a);
        if (!converted) return false;
        value = IndexArray(std::move(converted));
        return true;
    }

    static handle cast(const uos::bindings::IndexArray& src, return_value_policy, handle) {
        return src.inc_ref();
    }
};

}  // namespace pybind11::detail
