/// @file primitive_meshes.h
/// @brief Closed, outward-oriented triangle meshes of the URDF primitives (box, cylinder,
/// sphere, capsule), centred at the origin, so that they take the same route as mesh files.
/// Round surfaces are polyhedra circumscribed about the true surface (every face's plane at
/// least the radius from the axis or centre), so that spheres holding the mesh hold the true
/// solid; their vertices lie outside it by a factor 1 / cos(pi / segments) for the cylinder
/// and about 1 / cos(pi sqrt(2) / segments) for spheres and capsules (1.0021 and 1.0043 at 48).
#pragma once
#include "uos/core/triangle_mesh.h"

namespace uos {

/// @brief A box of edge lengths @p sizes (x, y, z), centred at the origin.
/// @throws uos::Error for a size that is not positive and finite.
TriangleMesh box_mesh(const Vec3& sizes);

/// @brief A cylinder of @p radius and @p length along z, centred at the origin, with
/// @p segments vertices around each cap.
/// @throws uos::Error for a radius or length that is not positive and finite, or segments < 3.
TriangleMesh cylinder_mesh(double radius, double length, int segments = 48);

/// @brief A sphere of @p radius at the origin: @p segments meridians, segments / 2 rings
/// (at least 2), poles on z.
/// @throws uos::Error for a radius that is not positive and finite, or segments < 3.
TriangleMesh sphere_mesh(double radius, int segments = 48);

/// @brief A capsule: a cylinder of @p radius and @p length (the straight part) along z,
/// centred, closed by hemispheres of @p radius (total length: length + 2 radius).
/// @throws uos::Error for a radius that is not positive and finite, a negative or non-finite
/// length, or segments < 3.
TriangleMesh capsule_mesh(double radius, double length, int segments = 48);

}  // namespace uos
