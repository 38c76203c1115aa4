/// @file link_sphere_files.h
/// @brief Write the sphere sets of a kinematic tree's links in the formats motion planners
/// and simulators read: URDF collision spheres, cuRobo's `collision_spheres` YAML, MuJoCo MJCF
/// and a plain JSON. Every writer goes through a temporary file renamed into place
/// (uos::replace_output_file), so a failure leaves an existing file as it was.
///
/// Every writer first checks the links and throws uos::Error naming the file (and the link)
/// for an empty or repeated link name, repeated joint names, a parent that is not one of the
/// links (or the link itself), a cycle of parents, an origin that is not finite or not a
/// rotation plus a translation, a joint axis that is zero or not finite, limits that are not
/// finite or have lower > upper (revolute and prismatic), or spheres that validate_spheres
/// refuses (counts that differ, a centre that is not finite, a radius that is not positive).
/// Numbers are written with the fewest digits that read back to the same double.
#pragma once
#include <string>
#include <vector>

#include "uos/io/link_spheres.h"

namespace uos {

/// @brief A URDF whose links' collision elements are their spheres.
/// @param source_urdf the robot's URDF text: every element is kept (visuals, joints,
/// inertials, transmissions, gazebo tags, comments) except each listed link's <collision>
/// elements, which become one `<collision name="sphere_K">` per sphere (`<origin xyz=centre
/// rpy="0 0 0"/>`, `<sphere radius>`; none for a link without spheres). The links' origins,
/// parents and joints are checked but not used (the source's joints stay). Empty: a new URDF
/// named @p robot_name built from the links' parents, origins and joints. Its root is the first link
/// without a parent; every other link without one hangs from it by a fixed joint at its origin
/// relative to that root's (so the URDF's frame is the first root's frame). Revolute and
/// prismatic joints get `<limit lower upper effort="0" velocity="0">` (LinkSpheres holds no
/// effort or velocity limits).
/// @throws uos::Error naming @p path for a bad link (above), a bad path or failed write,
/// @p source_urdf that is not XML with a <robot> root, or a listed link the source lacks.
void write_urdf_spheres(const std::string& path, const std::vector<LinkSpheres>& links,
                        const std::string& robot_name, const std::string& source_urdf = "");

/// @brief cuRobo's sphere file: a top-level `collision_spheres:` map, link name to a list of
/// `{center: [x, y, z], radius: r}` in the link frame (what a cuRobo robot configuration's
/// `collision_spheres:` entry points at, or pastes under `robot_cfg.kinematics`). Links
/// without spheres are left out (cuRobo lists only links that collide); every number has a
/// decimal point ("2.0", "1.0e-05"), so YAML 1.1 readers such as PyYAML read floats.
/// @throws uos::Error naming @p path for a bad link, a bad path or a failed write.
void write_curobo_yaml(const std::string& path, const std::vector<LinkSpheres>& links);

/// @brief A MuJoCo MJCF model named @p model_name: `<compiler angle="radian">`, the links as
/// nested <body name> elements in the order of the tree (pos, quat "w x y z" from the
/// origins; root links placed in the world), a <joint> per moving joint (revolute: hinge with
/// `limited="true" range`; continuous: an unlimited hinge; prismatic: slide; planar: two
/// slides and a hinge; floating: three slides and a ball), one `<geom type="sphere" pos size>`
/// per sphere.
/// @throws uos::Error naming @p path for a bad link, a bad path or a failed write.
void write_mjcf(const std::string& path, const std::vector<LinkSpheres>& links, const std::string& model_name);

/// @brief Plain JSON: {"links": [{"name", "parent" (null for a root), "origin": 4x4 row-major
/// (nested rows), "joint" (null for a root), "joint_type" ("fixed", "revolute", ...), "axis",
/// "lower", "upper", "worst_gap", "worst_protrusion", "diagonal", "seconds" (null when not
/// finite), "spheres": [{"center": [x, y, z], "radius": r}]}]}, in the links' order, one line
/// per field and per sphere.
/// @throws uos::Error naming @p path for a bad link, a bad path or a failed write.
void write_link_spheres_json(const std::string& path, const std::vector<LinkSpheres>& links);

/// @brief The writer for @p path's extension (.urdf, .yaml/.yml, .xml/.mjcf, .json, any
/// case); @p name is the URDF robot's or the MJCF model's name, @p source_urdf goes to
/// write_urdf_spheres (other formats ignore it).
/// @throws uos::Error naming @p path for another extension, or what the writer throws.
void write_link_spheres(const std::string& path, const std::vector<LinkSpheres>& links, const std::string& name,
                        const std::string& source_urdf = "");

/// @brief Throw uos::Error naming @p path unless write_link_spheres could write it (its
/// extension, its folder: check_output_path); nothing is created. Call it before long work.
void check_link_spheres_path(const std::string& path);

}  // namespace uos
