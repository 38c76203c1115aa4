// The Python module `uos`: a thin layer over the library. Arrays in, arrays out, the GIL
// released while the library computes, C++ errors raised as uos.UosError. One binding file
// per stage of the library (bind_<stage>.cpp).
#include <pybind11/pybind11.h>

#include <openvdb/openvdb.h>

#include <cstring>
#include <new>
#include <stdexcept>

#include "binding_support.h"
#include "uos/core/error.h"
#include "uos/core/version.h"
#include "uos/core/volume_grid.h"

namespace py = pybind11;
using namespace uos;
using namespace uos::bindings;

namespace {

/// Raise @p type with @p text: decoded as UTF-8 with bad bytes as \xNN escapes, since a
/// message may hold a file name's bytes and PyErr_SetString would fail on them, losing it.
void raise(PyObject* type, const char* text) {
    PyObject* message = PyUnicode_DecodeUTF8(text, Py_ssize_t(std::strlen(text)), "backslashreplace");
    if (!message) return;  // the decode's own error is set
    PyErr_SetObject(type, message);
    Py_DECREF(message);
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
            raise(cancelled.ptr(), e.what());
        } catch (const Error& e) {
            raise(uos_error.ptr(), e.what());
        } catch (const openvdb::Exception& e) {
            raise(uos_error.ptr(), e.what());
        } catch (const std::bad_alloc&) {
            PyErr_SetString(uos_error.ptr(), "out of memory: use a larger voxel size");
        } catch (const std::length_error&) {
            PyErr_SetString(uos_error.ptr(),
                            "the work would need more memory than can be addressed: use a larger voxel size or "
                            "check the input's counts and coordinates");
        }
    });

    // Types before the functions that return them: SimplifyResult (simplify) before the fit
    // (convert), RangeScan (core) first.
    bind_core(m);
    bind_io(m);
    bind_surface(m);
    bind_measure(m);
    bind_simplify(m);
    bind_convert(m);
    bind_match(m);
}
