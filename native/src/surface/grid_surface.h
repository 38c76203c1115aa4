// A closed triangle mesh of an OpenVDB grid's isosurface (volumeToMesh, quads split).
#pragma once
#include <openvdb/openvdb.h>
#include <openvdb/tools/VolumeToMesh.h>

#include <utility>

#include "uos/core/triangle_mesh.h"

namespace uos {

/// Triangles of the surface value == @p isovalue of @p grid, oriented outward.
inline TriangleMesh grid_surface(const openvdb::FloatGrid& grid, double isovalue, double adaptivity) {
    std::vector<openvdb::Vec3s> points;
    std::vector<openvdb::Vec3I> triangles;
    std::vector<openvdb::Vec4I> quads;
    openvdb::tools::volumeToMesh(grid, points, triangles, quads, isovalue, adaptivity, true);
    TriangleMesh mesh;
    mesh.vertices.reserve(points.size());
    for (const auto& p : points) mesh.vertices.emplace_back(p.x(), p.y(), p.z());
    mesh.triangles.reserve(triangles.size() + 2 * quads.size());
    for (const auto& t : triangles) mesh.triangles.push_back({t[0], t[1], t[2]});
    for (const auto& q : quads) {
        mesh.triangles.push_back({q[0], q[1], q[2]});
        mesh.triangles.push_back({q[0], q[2], q[3]});
    }
    // volumeToMesh's winding depends on the grid's class; make it outward: the enclosed
    // signed volume is then positive.
    double volume = 0.0;
    for (const auto& t : mesh.triangles)
        volume += mesh.vertices[t[0]].dot(mesh.vertices[t[1]].cross(mesh.vertices[t[2]]));
    if (volume < 0)
        for (auto& t : mesh.triangles) std::swap(t[1], t[2]);
    return mesh;
}

}  // namespace uos
