// blobby_mesh: the blobby surface of a sphere set (radii, blending, identical spheres).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <utility>

#include "test_support.h"
#include "uos/surface/blobby_mesh.h"
#include "uos/core/error.h"
#include "uos/io/mesh_io.h"
#include "uos/core/mesh_topology.h"
#include "uos/measure/union_measures.h"
#include "uos/surface/union_mesh.h"

using namespace uos;
using namespace uos::test;

TEST(BlobbyMesh, LoneSphereHasItsRadius) {
    const SphereSet s = make_sphere_set({Vec3(0.3, -0.2, 0.1)}, {1.0});
    SurfaceMeshOptions o;
    o.voxel_size = 0.02;
    const TriangleMesh m = blobby_mesh(s, 0.25, o);
    double worst = 0.0;
    for (const Vec3& v : m.vertices) worst = std::max(worst, std::abs((v - Vec3(0.3, -0.2, 0.1)).norm() - 1.0));
    EXPECT_LT(worst, o.voxel_size);
    EXPECT_TRUE(mesh_topology(m).closed);
    EXPECT_NEAR(signed_volume(m), 4.0 / 3.0 * M_PI, 0.01 * 4.0 / 3.0 * M_PI);
    EXPECT_NEAR(soft_object_kernel(0.0), 1.0, 1e-15);
    EXPECT_EQ(soft_object_kernel(1.0), 0.0);
}

TEST(BlobbyMesh, CloseSpheresBlendAndFarOnesDoNot) {
    // Two unit spheres 2.1 apart: a gap of 0.1. With blend 0.3 the surfaces merge into one
    // part; with blend 0.02 they stay two.
    const SphereSet s = make_sphere_set({Vec3(0, 0, 0), Vec3(2.1, 0, 0)}, {1.0, 1.0});
    SurfaceMeshOptions o;
    o.voxel_size = 0.02;
    EXPECT_EQ(mesh_topology(blobby_mesh(s, 0.3, o)).components, 1u);
    EXPECT_EQ(mesh_topology(blobby_mesh(s, 0.02, o)).components, 2u);
}

TEST(BlobbyMesh, IdenticalSpheresAreOneAtomOfTheirCombinedWeight) {
    // k copies: k w K(d / R) = 1/2 with w = 1/2 / K(r / R), a sphere of radius d solving
    // K(d / R) = K(r / R) / k.
    const double r = 0.5, blend = 0.3, big = r + blend;
    const int k = 1000;
    const SphereSet s = make_sphere_set(std::vector<Vec3>(k, Vec3(-1, 4, 2)), std::vector<double>(k, r));
    const double target = soft_object_kernel(r / big) / k;
    double lo = r / big, hi = 1.0;  // the kernel falls on [0, 1]
    for (int it = 0; it < 100; ++it) ((soft_object_kernel(0.5 * (lo + hi)) > target) ? lo : hi) = 0.5 * (lo + hi);
    const double d = 0.5 * (lo + hi) * big;
    SurfaceMeshOptions o;
    o.voxel_size = 0.01;
    const TriangleMesh m = blobby_mesh(s, blend, o);
    EXPECT_LT(worst_off_sphere(m, Vec3(-1, 4, 2), d), 2 * o.voxel_size);
    EXPECT_GT(d, r + 0.1);
}



TEST(BlobbyMesh, KernelKeepsItsPrecisionNearItsEdge) {
    // The expanded polynomial at a = 1 - e is about (20/9) e^2; computed as written it is
    // rounding noise for e below about 1e-8. The kernel must be positive, falling and within
    // a relative 1e-6 of (20/9) e^2 (1 - e) there (the next term of its expansion).
    double before = soft_object_kernel(1.0 - 1e-3);
    for (double step = 1e-4; step > 1e-15; step /= 10) {
        const double a = 1.0 - step, e = 1.0 - a;  // e: the distance to 1 of the double a, exactly
        const double k = soft_object_kernel(a);
        EXPECT_GT(k, 0.0) << e;
        EXPECT_LT(k, before) << e;
        EXPECT_NEAR(k / (20.0 / 9.0 * e * e), 1.0, 4 * e + 1e-12) << e;
        before = k;
    }
    // The written polynomial where it is well conditioned.
    for (double a : {0.1, 0.3, 0.5, 0.7, 0.9}) {
        const double a2 = a * a;
        EXPECT_NEAR(soft_object_kernel(a), 1 - 4.0 / 9 * a2 * a2 * a2 + 17.0 / 9 * a2 * a2 - 22.0 / 9 * a2, 1e-15) << a;
    }
}

TEST(BlobbyMesh, SmallBlendsGiveTheUnionAndTooSmallOnesAreRefused) {
    const SphereSet s = make_sphere_set({Vec3(0, 0, 0), Vec3(0.15, 0, 0)}, {0.1, 0.1});
    SurfaceMeshOptions o;
    o.voxel_size = 0.005;
    // 1e-6 of the radius (1e-7): the union's surface, within the grid's step (the field
    // jumps from its peak to 0 across the spheres' surfaces, so marching cubes places the
    // surface by the voxels' signs alone).
    const TriangleMesh m = blobby_mesh(s, 1e-7, o);
    EXPECT_TRUE(mesh_topology(m).closed);
    EXPECT_EQ(mesh_topology(m).components, 1u);
    for (const Vec3& v : m.vertices) {
        const double d = std::min((v - Vec3(0, 0, 0)).norm(), (v - Vec3(0.15, 0, 0)).norm()) - 0.1;
        ASSERT_LT(std::abs(d), 1.8 * o.voxel_size) << v.transpose();
    }
    try {
        blobby_mesh(s, 1e-9, o);
        ADD_FAILURE() << "a blend of 1e-8 of the radius was accepted";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("the blend 1e-09 is too small for spheres of radius up to 0.1"),
                  std::string::npos)
            << e.what();
    }
}
