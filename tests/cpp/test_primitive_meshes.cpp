// Primitive meshes: closed, outward, and of about the analytic volume.
#include <gtest/gtest.h>

#include <cmath>

#include "uos/error.h"
#include "uos/mesh_topology.h"
#include "uos/primitive_meshes.h"

namespace uos {
namespace {

/// The enclosed volume by the divergence theorem: positive for outward faces.
double signed_volume(const TriangleMesh& m) {
    double v = 0;
    for (const auto& t : m.triangles) v += m.vertices[t[0]].dot(m.vertices[t[1]].cross(m.vertices[t[2]]));
    return v / 6.0;
}

/// Every face of a convex solid around the origin faces away from it, and none is degenerate.
void expect_outward_convex(const TriangleMesh& m) {
    for (const auto& t : m.triangles) {
        const Vec3 a = m.vertices[t[0]], b = m.vertices[t[1]], c = m.vertices[t[2]];
        const Vec3 n = (b - a).cross(c - a);
        ASSERT_GT(n.norm(), 0.0);
        EXPECT_GT(n.dot((a + b + c) / 3.0), 0.0);
    }
}

void expect_closed(const TriangleMesh& m) {
    const MeshTopology t = mesh_topology(m);
    EXPECT_TRUE(t.is_polygon_mesh);
    EXPECT_TRUE(t.closed);
    EXPECT_EQ(t.components, 1u);
}

TEST(RobotPrimitiveMeshes, BoxIsExact) {
    const TriangleMesh m = box_mesh(Vec3(0.3, 0.2, 0.1));
    expect_closed(m);
    expect_outward_convex(m);
    EXPECT_NEAR(signed_volume(m), 0.3 * 0.2 * 0.1, 1e-15);
    Vec3 lo, hi;
    mesh_bounds(m, lo, hi);
    EXPECT_TRUE(lo.isApprox(Vec3(-0.15, -0.1, -0.05)));
    EXPECT_TRUE(hi.isApprox(Vec3(0.15, 0.1, 0.05)));
}

TEST(RobotPrimitiveMeshes, CylinderAlongZ) {
    const double r = 0.05, l = 0.2;
    const TriangleMesh m = cylinder_mesh(r, l, 48);
    expect_closed(m);
    expect_outward_convex(m);
    // An inscribed 48-gon: n/2 sin(2 pi/n) r^2 per unit length.
    const double polygon = 24 * std::sin(2 * M_PI / 48) * r * r * l;
    EXPECT_NEAR(signed_volume(m), polygon, 1e-12);
    EXPECT_NEAR(signed_volume(m), M_PI * r * r * l, 0.005 * M_PI * r * r * l);
    Vec3 lo, hi;
    mesh_bounds(m, lo, hi);
    EXPECT_DOUBLE_EQ(lo.z(), -0.1);
    EXPECT_DOUBLE_EQ(hi.z(), 0.1);
}

TEST(RobotPrimitiveMeshes, SphereVolume) {
    const double r = 0.7;
    const TriangleMesh m = sphere_mesh(r, 48);
    expect_closed(m);
    expect_outward_convex(m);
    const double v = 4.0 / 3.0 * M_PI * r * r * r;
    EXPECT_NEAR(signed_volume(m), v, 0.01 * v);
    EXPECT_LT(signed_volume(m), v);  // inscribed
    for (const auto& p : m.vertices) EXPECT_NEAR(p.norm(), r, 1e-12);
}

TEST(RobotPrimitiveMeshes, CapsuleVolume) {
    const double r = 0.03, l = 0.1;
    for (const double length : {l, 0.0}) {
        const TriangleMesh m = capsule_mesh(r, length, 48);
        expect_closed(m);
        expect_outward_convex(m);
        const double v = M_PI * r * r * length + 4.0 / 3.0 * M_PI * r * r * r;
        EXPECT_NEAR(signed_volume(m), v, 0.01 * v) << "length " << length;
        Vec3 lo, hi;
        mesh_bounds(m, lo, hi);
        EXPECT_NEAR(hi.z(), 0.5 * length + r, 1e-15);
        EXPECT_NEAR(lo.z(), -0.5 * length - r, 1e-15);
    }
}

TEST(RobotPrimitiveMeshes, CoarseSegments) {
    for (const TriangleMesh& m : {cylinder_mesh(1, 1, 3), sphere_mesh(1, 3), capsule_mesh(1, 1, 3)}) {
        expect_closed(m);
        expect_outward_convex(m);
    }
}

TEST(RobotPrimitiveMeshes, BadSizesThrow) {
    EXPECT_THROW(box_mesh(Vec3(1, 0, 1)), Error);
    EXPECT_THROW(box_mesh(Vec3(1, NAN, 1)), Error);
    EXPECT_THROW(cylinder_mesh(-1, 1), Error);
    EXPECT_THROW(cylinder_mesh(1, 0), Error);
    EXPECT_THROW(sphere_mesh(0), Error);
    EXPECT_THROW(sphere_mesh(1, 2), Error);
    EXPECT_THROW(capsule_mesh(1, -0.5), Error);
    EXPECT_THROW(capsule_mesh(INFINITY, 1), Error);
}

}  // namespace
}  // namespace uos
