// Both surface meshes through surface_mesh_options: writing and reading back, bad input,
// scale and offset, and the work limit.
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
    // A voxel over twice the largest radius: nothing but voxel cubes would be left. Given,
    // or automatic for spheres tiny next to their spread (1/600 of it is the finest).
    o.voxel_size = 2.5;
    const auto message = [](const SphereSet& set, const SurfaceMeshOptions& opt) {
        try {
            union_mesh(set, opt);
        } catch (const Error& e) {
            return std::string(e.what());
        }
        return std::string();
    };
    EXPECT_NE(message(s, o).find("the largest sphere (radius 1) is under half the voxel size 2.5"), std::string::npos)
        << message(s, o);
    o.voxel_size = 2.0;  // exactly half: still a sphere of the grid
    EXPECT_FALSE(union_mesh(s, o).triangles.empty());
    const SphereSet tiny = make_sphere_set({Vec3(0, 0, 0), Vec3(1, 0, 0)}, {1e-6, 1e-6});
    EXPECT_NE(message(tiny, SurfaceMeshOptions{}).find("the automatic one follows the spheres' spread"),
              std::string::npos)
        << message(tiny, SurfaceMeshOptions{});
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


