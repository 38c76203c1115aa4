// Bindings of the io stage (uos/io/): mesh, sphere and point-cloud files, and the sphere sets
// of kinematic trees (robots, parented Blender objects) for planners and simulators (URDF,
// cuRobo YAML, MJCF, JSON).
#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "binding_support.h"
#include "uos/io/link_sphere_files.h"
#include "uos/io/link_spheres.h"
#include "uos/io/mesh_io.h"
#include "uos/io/point_cloud_io.h"
#include "uos/io/sphere_io.h"

namespace uos::bindings {
namespace {

const std::set<std::string> kLinkKeys{"name",  "parent", "origin",    "centers",          "radii",
                                      "joint", "joint_type", "axis",  "lower",            "upper",
                                      "worst_gap", "worst_protrusion", "diagonal", "seconds"};

JointKind joint_kind(const std::string& s, const std::string& who) {
    if (s == "fixed") return JointKind::Fixed;
    if (s == "revolute") return JointKind::Revolute;
    if (s == "continuous") return JointKind::Continuous;
    if (s == "prismatic") return JointKind::Prismatic;
    if (s == "floating") return JointKind::Floating;
    if (s == "planar") return JointKind::Planar;
    throw Error(who + ": joint_type must be 'fixed', 'revolute', 'continuous', 'prismatic', 'floating' or "
                      "'planar', got '" + s + "'");
}

Eigen::Isometry3d to_origin(const DoubleArray& a, const std::string& who) {
    if (a.ndim() != 2 || a.shape(0) != 4 || a.shape(1) != 4) throw Error(who + ": origin must be a 4x4 array");
    auto r = a.unchecked<2>();
    Eigen::Matrix4d m;
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) m(i, j) = r(i, j);
    if (std::abs(m(3, 0)) + std::abs(m(3, 1)) + std::abs(m(3, 2)) + std::abs(m(3, 3) - 1.0) > 1e-9)
        throw Error(who + ": origin's last row must be 0 0 0 1");
    Eigen::Isometry3d x = Eigen::Isometry3d::Identity();
    x.matrix().topRows<3>() = m.topRows<3>();  // a rotation, checked by the writer
    return x;
}

/// d[key] as a T, or a TypeError naming the link, the key, what it must be and what it is
/// (pybind11's own cast error names neither).
template <class T>
T value_of(const py::dict& d, const char* key, const std::string& who, const char* what) {
    const py::object v = d[key];
    const auto wrong = [&] {
        return py::type_error(who + ": '" + key + "' must be " + what + ", got " +
                              std::string(py::str(py::type::of(v).attr("__name__"))));
    };
    try {
        return v.cast<T>();
    } catch (const py::cast_error&) {
        throw wrong();
    } catch (py::error_already_set& e) {  // numpy's own refusal ("could not convert string to float")
        if (!e.matches(PyExc_ValueError) && !e.matches(PyExc_TypeError)) throw;
        throw wrong();
    }
}

/// One link dict of write_link_spheres (keys in the .pyi), read with the GIL held.
LinkSpheres to_link(const py::handle& item, std::size_t index) {
    if (!py::isinstance<py::dict>(item)) throw Error("links[" + std::to_string(index) + "] must be a dict");
    const py::dict d = py::reinterpret_borrow<py::dict>(item);
    if (!d.contains("name")) throw Error("links[" + std::to_string(index) + "] has no 'name'");
    LinkSpheres l;
    l.name = value_of<std::string>(d, "name", "links[" + std::to_string(index) + "]", "a string");
    const std::string who = "link '" + l.name + "'";
    for (const auto& kv : d) {
        const std::string key = py::str(kv.first);
        if (!kLinkKeys.count(key)) throw Error(who + ": unknown key '" + key + "'");
    }
    const auto get = [&](const char* key) { return d.contains(key) && !d[key].is_none(); };
    if (get("parent")) l.parent = value_of<std::string>(d, "parent", who, "a string");
    if (get("origin")) l.origin = to_origin(value_of<DoubleArray>(d, "origin", who, "an array of numbers"), who);
    if (get("centers") || get("radii")) {
        if (!get("centers") || !get("radii")) throw Error(who + ": give both centers and radii, or neither");
        try {
            l.spheres = to_spheres(value_of<DoubleArray>(d, "centers", who, "an array of numbers"), value_of<DoubleArray>(d, "radii", who, "an array of numbers"));
        } catch (const Error& e) {
            throw Error(who + ": " + e.what());
        }
    }
    if (get("joint")) l.joint = value_of<std::string>(d, "joint", who, "a string");
    if (get("joint_type")) l.joint_kind = joint_kind(value_of<std::string>(d, "joint_type", who, "a string"), who);
    if (get("axis")) {
        const DoubleArray axis = value_of<DoubleArray>(d, "axis", who, "an array of numbers");
        if (axis.ndim() != 1 || axis.shape(0) != 3) throw Error(who + ": axis must be 3 numbers");
        l.axis = Eigen::Vector3d(axis.at(0), axis.at(1), axis.at(2));
    }
    if (get("lower")) l.lower = value_of<double>(d, "lower", who, "a number");
    if (get("upper")) l.upper = value_of<double>(d, "upper", who, "a number");
    if (get("worst_gap")) l.worst_gap = value_of<double>(d, "worst_gap", who, "a number");
    if (get("worst_protrusion")) l.worst_protrusion = value_of<double>(d, "worst_protrusion", who, "a number");
    if (get("diagonal")) l.diagonal = value_of<double>(d, "diagonal", who, "a number");
    if (get("seconds")) l.seconds = value_of<double>(d, "seconds", who, "a number");
    return l;
}

}  // namespace

void bind_io(py::module_& m) {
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

    m.def("read_point_cloud", &read_point_cloud, py::arg("path"), py::call_guard<py::gil_scoped_release>(),
          "A point-cloud PLY: x y z with nx ny nz, view_x view_y view_z, or a "
          "'comment scanner_position X Y Z' header line; 'comment scan_spacing D' gives delta.");
    m.def("write_point_cloud", &write_point_cloud, py::arg("path"), py::arg("scan"), py::kw_only(),
          py::arg("ascii") = false, py::call_guard<py::gil_scoped_release>(),
          "Write a scan as a point-cloud PLY (temporary file, then rename).");
    m.def("is_point_cloud_ply", &is_point_cloud_ply, py::arg("path"), py::call_guard<py::gil_scoped_release>(),
          "True for a PLY with vertices but no faces and no radius property.");

    m.def("write_link_spheres",
          [](const std::string& path, const py::sequence& links, const std::string& name,
             const std::string& source_urdf) {
              std::vector<LinkSpheres> ls;
              for (std::size_t i = 0; i < links.size(); ++i) ls.push_back(to_link(links[i], i));
              without_gil([&] { write_link_spheres(path, ls, name, source_urdf); return 0; });
          },
          py::arg("path"), py::arg("links"), py::arg("name") = "spheres", py::arg("source_urdf") = "",
          "Write the sphere sets of a tree of links; the extension picks the format: .urdf (collision spheres; "
          "with source_urdf, that robot with its links' collisions replaced), .yaml/.yml (cuRobo's "
          "collision_spheres), .xml/.mjcf (MuJoCo bodies with sphere geoms), .json. Each link is a dict: name, "
          "and optionally parent, origin (4x4, the link frame in its parent's), centers (N,3) and radii (N,) in "
          "the link frame, joint, joint_type, axis, lower, upper, worst_gap, worst_protrusion, diagonal, seconds.");
}

}  // namespace uos::bindings
