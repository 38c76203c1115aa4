/// @file robot_model.h
/// @brief A robot read from a URDF (urdfdom): per link the geometry to fit spheres to, and
/// the joints of its tree.
#pragma once
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "uos/io/link_spheres.h"
#include "uos/core/sphere_set.h"

namespace uos {

/// @brief A URDF geometry's shape. Capsule is the non-standard `<capsule radius length>`
/// of Drake and Gazebo (urdfdom does not know it).
enum class GeometryKind { Box, Cylinder, Sphere, Mesh, Capsule };

/// @brief One <collision> (or <visual>) geometry of a link.
struct LinkGeometry {
    GeometryKind kind = GeometryKind::Box;
    /// The geometry's frame in the link frame (the element's <origin>).
    Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();
    Vec3 size = Vec3::Zero();    ///< Box: edge lengths
    double radius = 0.0;         ///< Cylinder, Sphere, Capsule
    double length = 0.0;         ///< Cylinder, Capsule (the straight part), along z
    std::string filename;        ///< Mesh: as the URDF writes it (package://, file://, relative)
    std::string mesh_path;       ///< Mesh: the file it resolves to (exists)
    Vec3 scale = Vec3::Ones();   ///< Mesh: per-axis scale of its vertices
};

/// @brief A link and the geometry its spheres are fitted to.
struct RobotLink {
    std::string name;
    /// Its collision geometries, or its visual ones when it has no collision element.
    std::vector<LinkGeometry> geometries;
    bool from_visual = false;  ///< geometries are the visuals (no <collision>)
};

/// @brief A joint: where the child link's frame sits in the parent's, and how it moves.
struct RobotJoint {
    std::string name, parent, child;
    Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  ///< child frame in the parent frame at q = 0
    JointKind kind = JointKind::Fixed;
    Vec3 axis = Vec3::UnitX();     ///< in the child (joint) frame
    double lower = 0.0, upper = 0.0;  ///< limits (revolute, prismatic; 0 when absent)
};

/// @brief A robot: links from the root down (each after its parent, siblings in file order).
struct RobotModel {
    std::string name;     ///< the <robot name>
    std::string path;     ///< the URDF file ("" when parsed from text)
    std::string source;   ///< the URDF text as read (capsules and all): writers keep it
    std::vector<RobotLink> links;
    std::vector<RobotJoint> joints;  ///< one per non-root link, in the order of links

    /// @brief The joint whose child is @p link, or nullptr for the root.
    const RobotJoint* parent_joint(const std::string& link) const;
};

/// @brief Read the URDF file @p path (see parse_robot).
/// @throws uos::Error naming @p path when it cannot be read or parsed (urdfdom's own
/// message included), and as parse_robot.
RobotModel read_robot(const std::string& path);

/// @brief Parse URDF text. Mesh filenames are resolved: `package://NAME/REST` to REST in a
/// folder NAME found upwards from @p base_dir or in a folder of $ROS_PACKAGE_PATH (itself
/// NAME, or holding NAME); `file:///ABS` as the absolute path; any other path relative to
/// @p base_dir. Capsules are read from `<capsule radius=".." length=".."/>` (attributes) or
/// Gazebo's `<capsule><radius>..</radius><length>..</length></capsule>`.
/// @param what names the text in errors (the file).
/// @throws uos::Error naming @p what for text that is not a URDF (urdfdom's message), a
/// capsule without a positive radius or with a negative length, and naming the link and the
/// file for a mesh that does not exist.
RobotModel parse_robot(const std::string& urdf, const std::string& base_dir, const std::string& what);

/// @brief The file a URDF mesh @p filename names (rules of parse_robot), whether or not it
/// exists; "" for a package:// whose package folder is not found.
std::string resolve_mesh_filename(const std::string& filename, const std::string& base_dir);

}  // namespace uos
