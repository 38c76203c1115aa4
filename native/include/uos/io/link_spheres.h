/// @file link_spheres.h
/// @brief Sphere sets attached to the links of a kinematic tree (a robot, or Blender objects
/// parented to one root): what `uos robot` makes and what the sphere-set files write.
#pragma once
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "uos/core/sphere_set.h"

namespace uos {

/// @brief How a link moves relative to its parent (URDF's joint types that MJCF can express).
enum class JointKind { Fixed, Revolute, Continuous, Prismatic, Floating, Planar };

/// @brief One link: its spheres in the link's own frame, where it sits, and the fit's figures.
struct LinkSpheres {
    std::string name;    ///< the link's name (URDF link name, Blender object name)
    std::string parent;  ///< the parent link's name; empty for a root link
    /// The link frame in its parent's frame (the URDF joint origin); for a root link, in the
    /// world (Blender: the object's world transform; URDF root: identity). Metres for robots.
    Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();
    std::string joint;   ///< the joint's name to the parent (empty for a root link)
    JointKind joint_kind = JointKind::Fixed;
    Eigen::Vector3d axis = Eigen::Vector3d::UnitX();  ///< joint axis in the link frame
    double lower = 0.0, upper = 0.0;                  ///< joint limits (revolute, prismatic)

    SphereSet spheres;  ///< centres and radii in the link frame (may be empty: no geometry)
    /// How far any point of the link's solid lies outside the union of its spheres (a bound;
    /// 0 when the cover is certified), in the link frame's units.
    double worst_gap = 0.0;
    /// How far the union reaches outside the link's solid (largest distance from a point of
    /// the union's surface to the solid, outside it), in the same units.
    double worst_protrusion = 0.0;
    bool cover_certified = false;  ///< the fit proved that the union contains the link's solid
    double diagonal = 0.0;  ///< the link geometry's bounding-box diagonal (for the % figures)
    double seconds = 0.0;   ///< wall time of the link's fit
};

}  // namespace uos
