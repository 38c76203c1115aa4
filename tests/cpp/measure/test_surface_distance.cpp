// surface_distance: two-sided distances between a union of spheres and a mesh, against
// answers known in closed form (a ball and its shifted mesh), each direction on its own, the
// stray spheres, and the default sampling.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "test_shapes.h"
#include "uos/core/error.h"
#include "uos/measure/surface_distance.h"

namespace uos {
namespace {

using test::uv_sphere;

TEST(SurfaceDistance, SphereAgainstItsMeshAndAShiftedMesh) {
    const auto ball = make_sphere_set({Vec3(0, 0, 0)}, {1.0});
    const double spacing = 0.02;
    const auto same = union_mesh_distance(ball, uv_sphere(Vec3(0, 0, 0), 1.0, 64, 128), spacing);
    // Chord error of the tessellation is about 1 - cos(pi / 64) < 1.3e-3.
    EXPECT_LT(same.hausdorff, spacing);
    EXPECT_LT(same.mean, 0.005);
    EXPECT_DOUBLE_EQ(same.accuracy, spacing);
    const auto shifted = union_mesh_distance(ball, uv_sphere(Vec3(0.1, 0, 0), 1.0, 64, 128), spacing);
    // Two unit spheres 0.1 apart: every point of each is within 0.1 of the other, and the
    // two points on the axis are exactly 0.1 away.
    EXPECT_NEAR(shifted.hausdorff, 0.1, spacing);
    EXPECT_NEAR(shifted.union_to_mesh, 0.1, spacing);
    EXPECT_NEAR(shifted.mesh_to_union, 0.1, spacing);
    EXPECT_EQ(shifted.hausdorff, std::max(shifted.union_to_mesh, shifted.mesh_to_union));
    // The mean distance between them is 0.1 * mean |cos| = 0.05 over the sphere.
    EXPECT_NEAR(shifted.mean, 0.05, 0.01);
    EXPECT_GT(shifted.union_samples, 1000u);
    EXPECT_GT(shifted.mesh_samples, 1000u);
}

TEST(SurfaceDistance, EachDirectionSeesOnlyWhatItMeasures) {
    // A ball of radius 0.5 inside a unit sphere mesh, touching it at (1, 0, 0): the union's
    // surface is within 1 of the mesh, but the mesh's far side is 1 from the union.
    const auto inner = make_sphere_set({Vec3(0.5, 0, 0)}, {0.5});
    const auto d = union_mesh_distance(inner, uv_sphere(Vec3(0, 0, 0), 1.0, 48, 96), 0.02);
    // Union -> mesh: the union's point farthest from the unit sphere is (0, 0, 0), at 1.
    EXPECT_NEAR(d.union_to_mesh, 1.0, 0.02);
    // Mesh -> union: the mesh's point (-1, 0, 0) is 1.5 from the centre, 1 from the ball.
    EXPECT_NEAR(d.mesh_to_union, 1.0, 0.03);
    // A mesh of half the ball's size at its centre: the union is at most 0.25 from it, and
    // the mesh is 0.25 from the union everywhere.
    const auto small = union_mesh_distance(inner, uv_sphere(Vec3(0.5, 0, 0), 0.25, 32, 64), 0.01);
    EXPECT_NEAR(small.union_to_mesh, 0.25, 0.01);
    EXPECT_NEAR(small.mesh_to_union, 0.25, 0.01);
    EXPECT_NEAR(small.mean, 0.25, 0.01);
}

TEST(SurfaceDistance, FarSpheresAreTheStraysAndSamplesGivenMatchSpheresGiven) {
    // Three spheres on a unit sphere mesh's surface, and one stray 1.5 out along z.
    const auto spheres = make_sphere_set({Vec3(0, 0, 0), Vec3(0.2, 0, 0), Vec3(0, 0, 2.5), Vec3(-0.2, 0, 0)},
                                         {1.0, 0.8, 0.1, 0.8});
    const TriangleMesh mesh = uv_sphere(Vec3(0, 0, 0), 1.0, 48, 96);
    const auto d = union_mesh_distance(spheres, mesh, 0.02, 0.0, 0.5);
    EXPECT_EQ(d.far_spheres, (std::vector<std::uint32_t>{2}));
    EXPECT_NEAR(d.union_to_mesh, 2.6 - 1.0, 0.02);  // the stray's top
    EXPECT_TRUE(union_mesh_distance(spheres, mesh, 0.02).far_spheres.empty());  // not asked for
    // The same samples, taken once.
    const auto samples = union_surface_samples(spheres, 0.02);
    EXPECT_EQ(samples.points.size(), samples.owners.size());
    const auto again = union_mesh_distance(samples, mesh, 0.0, 0.5);
    EXPECT_EQ(again.hausdorff, d.hausdorff);
    EXPECT_EQ(again.mean, d.mean);
    EXPECT_EQ(again.far_spheres, d.far_spheres);
    EXPECT_EQ(again.union_samples, d.union_samples);
    EXPECT_EQ(again.mesh_samples, d.mesh_samples);
    // A coarser mesh spacing states the coarser accuracy.
    EXPECT_DOUBLE_EQ(union_mesh_distance(samples, mesh, 0.05).accuracy, 0.05);
}

TEST(SurfaceDistance, SpacingZeroIsTheDefaultSampling) {
    // Spacing 0: the union at default_distance_spacing, the mesh at 1/500 of its diagonal.
    const auto ball = make_sphere_set({Vec3(0, 0, 0), Vec3(0.8, 0, 0)}, {1.0, 0.6});
    const TriangleMesh mesh = uv_sphere(Vec3(0.1, 0, 0), 1.0, 32, 64);
    Vec3 lo, hi;
    mesh_bounds(mesh, lo, hi);
    const double h = default_distance_spacing(ball, mesh);
    EXPECT_NEAR(h, (hi - lo).norm() / 500.0, 1e-12);  // two spheres are far from 4 million samples
    const auto given = union_mesh_distance(ball, mesh, h, (hi - lo).norm() / 500.0);
    const auto by_default = union_mesh_distance(ball, mesh, 0.0);
    EXPECT_EQ(by_default.hausdorff, given.hausdorff);
    EXPECT_EQ(by_default.mean, given.mean);
    EXPECT_EQ(by_default.accuracy, given.accuracy);
    EXPECT_EQ(by_default.union_samples, given.union_samples);
    EXPECT_EQ(by_default.mesh_samples, given.mesh_samples);
    // Many large spheres would need far more samples: the default spacing grows.
    std::vector<Vec3> c(20000, Vec3::Zero());
    for (std::size_t i = 0; i < c.size(); ++i) c[i] = Vec3(1e-4 * double(i), 0, 0);
    const SphereSet many = make_sphere_set(c, std::vector<double>(c.size(), 1.0));
    EXPECT_GT(default_distance_spacing(many, mesh), 2 * h);
}

TEST(SurfaceDistance, BadInputIsAnError) {
    const auto ball = make_sphere_set({Vec3(0, 0, 0)}, {1.0});
    const TriangleMesh mesh = uv_sphere(Vec3(0, 0, 0), 1.0, 16, 32);
    EXPECT_THROW(union_mesh_distance(ball, mesh, -1.0), Error);
    EXPECT_THROW(union_mesh_distance(ball, mesh, 0.0, 0.0, -1.0), Error);
    EXPECT_THROW(union_mesh_distance(SphereSet{}, mesh, 0.0), Error);
    EXPECT_THROW(union_mesh_distance(SphereSet{}, mesh, 0.1), Error);
    EXPECT_THROW(union_surface_samples(SphereSet{}, 0.1), Error);
    TriangleMesh broken = mesh;
    broken.triangles[0][1] = std::uint32_t(broken.vertices.size());  // out of range
    EXPECT_THROW(union_mesh_distance(ball, broken, 0.1), Error);
    // Bad spheres are named (a NaN radius made the union's sampling loop without end).
    for (const auto& bad : {make_sphere_set({Vec3(0, 0, 0), Vec3(1, 0, 0)}, {1.0, std::nan("")}),
                            make_sphere_set({Vec3(0, 0, 0), Vec3(1, 0, 0)}, {1.0, -1.0}),
                            make_sphere_set({Vec3(0, 0, 0), Vec3(std::nan(""), 0, 0)}, {1.0, 1.0})}) {
        try {
            union_mesh_distance(bad, mesh, 0.0);
            ADD_FAILURE() << "a bad sphere was accepted";
        } catch (const Error& e) {
            EXPECT_NE(std::string(e.what()).find("sphere 1"), std::string::npos) << e.what();
        }
    }
    EXPECT_THROW(union_mesh_distance(ball, mesh, std::numeric_limits<double>::infinity()), Error);
    UnionSurfaceSamples no_owners = union_surface_samples(ball, 0.1);
    no_owners.owners.pop_back();
    EXPECT_THROW(union_mesh_distance(no_owners, mesh), Error);
}

}  // namespace
}  // namespace uos
