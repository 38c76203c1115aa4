// Surfaces of sphere sets: the union's (ParticlesToLevelSet) and the blobby one.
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

namespace {

/// Signed volume enclosed by a closed triangle mesh (positive when oriented outward).
double signed_volume(const TriangleMesh& m) {
    double v = 0.0;
    for (const auto& t : m.triangles)
        v += m.vertices[t[0]].dot(m.vertices[t[1]].cross(m.vertices[t[2]])) / 6.0;
    return v;
}

}  // namespace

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

TEST(SurfaceMeshes, WriteAndReadBack) {
    const SphereSet s = make_sphere_set({Vec3(0, 0, 0)}, {1.0});
    SurfaceMeshOptions o;
    o.voxel_size = 0.1;
    const TriangleMesh m = union_mesh(s, o);
    const auto dir = std::filesystem::temp_directory_path() / "uos_surface_test";
    std::filesystem::create_directories(dir);
    for (const char* ext : {".obj", ".ply", ".off", ".stl"}) {
        const std::string path = (dir / (std::string("ball") + ext)).string();
        write_mesh(path, m);
        const TriangleMesh back = read_mesh(path);
        EXPECT_EQ(back.triangles.size(), m.triangles.size()) << ext;
        EXPECT_NEAR(signed_volume(back), signed_volume(m), 1e-4 * signed_volume(m)) << ext;
    }
    EXPECT_THROW(write_mesh((dir / "ball.xyz").string(), m), Error);
    std::filesystem::remove_all(dir);
}

TEST(SurfaceMeshes, RejectBadInput) {
    const SphereSet s = make_sphere_set({Vec3(0, 0, 0)}, {1.0});
    EXPECT_THROW(union_mesh(SphereSet{}), Error);
    EXPECT_THROW(blobby_mesh(s, 0.0), Error);
    EXPECT_THROW(blobby_mesh(s, std::nan("")), Error);
    SurfaceMeshOptions o;
    o.adaptivity = 2.0;
    EXPECT_THROW(union_mesh(s, o), Error);
    o.adaptivity = 0.0;
    o.voxel_size = -1.0;
    EXPECT_THROW(union_mesh(s, o), Error);
}

namespace {

/// Largest | |v - c| - r | over the mesh's vertices.
double worst_off_sphere(const TriangleMesh& m, const Vec3& c, double r) {
    double worst = 0.0;
    for (const Vec3& v : m.vertices) worst = std::max(worst, std::abs((v - c).norm() - r));
    return worst;
}

}  // namespace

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

TEST(SurfaceMeshes, AreTheSameAtAnyScaleAndOffset) {
    // OpenVDB refuses voxels below ~1e-8 and keeps float points: the grids are in voxel
    // units about the spheres, so 1e-9 scale and a 1e7 offset mesh like the unit set.
    const SphereSet s = make_sphere_set({Vec3(0, 0, 0), Vec3(1.2, 0, 0), Vec3(0.5, 0.9, 0.2)}, {1.0, 0.7, 0.5});
    const TriangleMesh ref = union_mesh(s), ref_blob = blobby_mesh(s, 0.2);
    for (const auto& [scale, offset] : {std::pair{1e-9, 0.0}, std::pair{1e9, 0.0}, std::pair{1.0, 1e7}}) {
        SphereSet t = s;
        t.centers = (s.centers * scale).array() + offset;
        t.radii = s.radii * scale;
        const TriangleMesh m = union_mesh(t), b = blobby_mesh(t, 0.2 * scale);
        ASSERT_EQ(m.vertices.size(), ref.vertices.size()) << scale << " " << offset;
        ASSERT_EQ(b.vertices.size(), ref_blob.vertices.size()) << scale << " " << offset;
        double worst = 0.0;
        for (std::size_t k = 0; k < m.vertices.size(); ++k)
            worst = std::max(worst, ((m.vertices[k] - Vec3::Constant(offset)) / scale - ref.vertices[k]).norm());
        for (std::size_t k = 0; k < b.vertices.size(); ++k)
            worst = std::max(worst, ((b.vertices[k] - Vec3::Constant(offset)) / scale - ref_blob.vertices[k]).norm());
        EXPECT_LT(worst, 1e-6) << scale << " " << offset;
    }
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

TEST(SurfaceMeshes, TooMuchWorkIsAnErrorThatNamesAVoxelSize) {
    // 20,000 distinct overlapping spheres at a fine voxel: far over the limit.
    std::vector<Vec3> c;
    for (int i = 0; i < 20000; ++i) c.emplace_back(1e-3 * (i % 37), 1e-3 * (i % 41), 1e-3 * (i % 43));
    const SphereSet s = make_sphere_set(c, std::vector<double>(c.size(), 1.0));
    SurfaceMeshOptions o;
    o.voxel_size = 0.01;
    for (int blobby = 0; blobby < 2; ++blobby) {
        try {
            if (blobby) blobby_mesh(s, 0.1, o);
            else union_mesh(s, o);
            ADD_FAILURE() << "no error";
        } catch (const Error& e) {
            EXPECT_NE(std::string(e.what()).find("voxel size of at least"), std::string::npos) << e.what();
            EXPECT_NE(std::string(e.what()).find("simplify"), std::string::npos) << e.what();
        }
    }
    o.voxel_size = 1e-9;  // beyond the float points' reach as well
    EXPECT_THROW(union_mesh(make_sphere_set({Vec3(0, 0, 0), Vec3(1, 0, 0)}, {0.001, 0.001}), o), Error);
}
