// Primitive meshes: closed, outward, circumscribed about the true solid (each face's plane at
// least the radius from the core, so spheres holding the mesh hold the solid), and of about
// the analytic volume.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "test_support.h"
#include "uos/core/error.h"
#include "uos/core/mesh_topology.h"
#include "uos/convert/internal/primitive_meshes.h"

namespace uos {
namespace {

using test::signed_volume;  // the divergence theorem: positive for outward faces

/// Every face of a convex solid around the origin faces away from it, and none is degenerate.
void expect_outward_convex(const TriangleMesh& m) {
    for (const auto& t : m.triangles) {
        const Vec3 a = m.vertices[t[0]], b = m.vertices[t[1]], c = m.vertices[t[2]];
        const Vec3 n = (b - a).cross(c - a);
        ASSERT_GT(n.norm(), 0.0);
        EXPECT_GT(n.dot((a + b + c) / 3.0), 0.0);
    }
}

/// Every face of @p m lies at least @p radius from the axis segment |z| <= @p half (its plane
/// n.x = n.a is n.a - |n_z| half from the segment), except faces in the planes z = +-@p cap
/// when @p cap > 0 (a cylinder's flat caps).
void expect_circumscribes(const TriangleMesh& m, double radius, double half, double cap = 0) {
    double nearest = 1e300;
    for (const auto& t : m.triangles) {
        const Vec3 a = m.vertices[t[0]], b = m.vertices[t[1]], c = m.vertices[t[2]];
        const Vec3 n = (b - a).cross(c - a).normalized();
        if (cap > 0 && std::abs(std::abs(n.z()) - 1) < 1e-12) {
            EXPECT_NEAR(std::abs(n.dot(a)), cap, 1e-12);
            continue;
        }
        nearest = std::min(nearest, n.dot(a) - std::abs(n.z()) * half);
    }
    EXPECT_GE(nearest, radius * (1 - 1e-12)) << "a face cuts into the solid";
    EXPECT_LE(nearest, radius * (1 + 1e-9)) << "no face touches the solid: needlessly large";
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
    expect_circumscribes(m, r, 0.5 * l, 0.5 * l);
    // A circumscribed 48-gon: n tan(pi/n) r^2 per unit length.
    const double polygon = 48 * std::tan(M_PI / 48) * r * r * l;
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
    expect_circumscribes(m, r, 0.0);
    EXPECT_NEAR(signed_volume(m), v, 0.01 * v);
    EXPECT_GT(signed_volume(m), v);  // circumscribed
    // The vertices on one sphere, a little outside the true one.
    const double k = m.vertices.front().norm() / r;
    EXPECT_GT(k, 1.0);
    EXPECT_LT(k, 1.005);
    for (const auto& p : m.vertices) EXPECT_NEAR(p.norm(), k * r, 1e-12);
}

TEST(RobotPrimitiveMeshes, CapsuleVolume) {
    const double r = 0.03, l = 0.1;
    for (const double length : {l, 0.0}) {
        const TriangleMesh m = capsule_mesh(r, length, 48);
        expect_closed(m);
        expect_outward_convex(m);
        const double v = M_PI * r * r * length + 4.0 / 3.0 * M_PI * r * r * r;
        expect_circumscribes(m, r, 0.5 * length);
        EXPECT_NEAR(signed_volume(m), v, 0.01 * v) << "length " << length;
        EXPECT_GT(signed_volume(m), v) << "length " << length;
        Vec3 lo, hi;
        mesh_bounds(m, lo, hi);
        EXPECT_GE(hi.z(), 0.5 * length + r);
        EXPECT_LT(hi.z(), 0.5 * length + 1.005 * r);
        EXPECT_NEAR(lo.z(), -hi.z(), 1e-15);
    }
}

TEST(RobotPrimitiveMeshes, CoarseSegments) {
    for (const TriangleMesh& m : {cylinder_mesh(1, 1, 3), sphere_mesh(1, 3), capsule_mesh(1, 1, 3)}) {
        expect_closed(m);
        expect_outward_convex(m);
    }
    expect_circumscribes(cylinder_mesh(1, 1, 3), 1, 0.5, 0.5);
    expect_circumscribes(sphere_mesh(1, 3), 1, 0.0);
    expect_circumscribes(capsule_mesh(1, 1, 3), 1, 0.5);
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
