// union_mesh: the union's surface (ParticlesToLevelSet): volume, vertices on the union,
// identical and very unequal spheres.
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

TEST(UnionMesh, VolumeMatchesTheExactMeasureWithinOnePercent) {
    const SphereSet s = fitted_spheres(read_mesh(cgal_mesh("bunny00.off")), 64, 256);
    const TriangleMesh m = union_mesh(s);
    const MeshTopology top = mesh_topology(m);
    EXPECT_TRUE(top.closed);
    EXPECT_TRUE(top.is_polygon_mesh);
    const double exact = measure_union(s).volume;
    EXPECT_NEAR(signed_volume(m), exact, 0.01 * exact);
    std::printf("    union mesh: %zu triangles, volume %.6g vs exact %.6g\n", m.triangles.size(), signed_volume(m), exact);
}

TEST(UnionMesh, VerticesLieOnTheUnionsSurface) {
    const SphereSet s = make_sphere_set({Vec3(0, 0, 0), Vec3(1.2, 0, 0), Vec3(0.5, 0.9, 0.2)}, {1.0, 0.7, 0.5});
    SurfaceMeshOptions o;
    o.voxel_size = 0.02;
    const TriangleMesh m = union_mesh(s, o);
    double worst = 0.0;
    for (const Vec3& v : m.vertices) {
        double d = std::numeric_limits<double>::infinity();  // signed distance to the union
        for (Eigen::Index i = 0; i < 3; ++i) d = std::min(d, (v - s.centers.row(i).transpose()).norm() - s.radii[i]);
        worst = std::max(worst, std::abs(d));
    }
    EXPECT_LT(worst, o.voxel_size);
    EXPECT_NEAR(signed_volume(m), measure_union(s).volume, 0.01 * measure_union(s).volume);
}

TEST(UnionMesh, HundredThousandIdenticalSpheresMeshAsOne) {
    // Issue 14: every copy was rasterised (minutes); copies are merged first.
    const std::size_t n = 100000;
    const SphereSet many = make_sphere_set(std::vector<Vec3>(n, Vec3(1, 2, 3)), std::vector<double>(n, 0.5));
    const SphereSet one = make_sphere_set({Vec3(1, 2, 3)}, {0.5});
    const TriangleMesh m = union_mesh(many), single = union_mesh(one);
    EXPECT_EQ(m.vertices.size(), single.vertices.size());
    EXPECT_EQ(m.triangles.size(), single.triangles.size());
    EXPECT_LT(worst_off_sphere(m, Vec3(1, 2, 3), 0.5), surface_voxel_size(many, {}));
    EXPECT_TRUE(mesh_topology(m).closed);
}

TEST(UnionMesh, ALargeSphereBesideATinyOneIsMeshed) {
    // The tiny sphere makes the voxel small, so the large one spans over 100 voxels, where
    // OpenVDB's default limit skipped it and the mesh had no surface.
    const SphereSet s = make_sphere_set({Vec3(0, 0, 0), Vec3(0.5, 0.5, 0.5)}, {1.0, 0.001});
    const TriangleMesh m = union_mesh(s);
    EXPECT_GT(1.0 / surface_voxel_size(s, {}), 100.0);
    EXPECT_LT(worst_off_sphere(m, Vec3(0, 0, 0), 1.0), surface_voxel_size(s, {}));
    EXPECT_NEAR(signed_volume(m), 4.0 / 3.0 * M_PI, 0.01 * 4.0 / 3.0 * M_PI);
}


