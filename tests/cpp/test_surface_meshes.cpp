// Surfaces of sphere sets: the union's (ParticlesToLevelSet) and the blobby one.
#include <gtest/gtest.h>

#include <filesystem>

#include "test_support.h"
#include "uos/blobby_mesh.h"
#include "uos/error.h"
#include "uos/mesh_io.h"
#include "uos/mesh_topology.h"
#include "uos/union_measures.h"
#include "uos/union_mesh.h"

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
