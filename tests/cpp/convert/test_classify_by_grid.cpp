// classify_by_grid: a Delaunay sphere takes the class of the voxel it holds nearest its
// centre, else of the trilinear value at its centre; against an analytic level set and a
// grid built voxel by voxel.
#include <gtest/gtest.h>

#include <openvdb/tools/LevelSetSphere.h>

#include <cmath>
#include <random>

#include "uos/convert/internal/classify_by_grid.h"

namespace uos {
namespace {

DelaunaySphere sphere_at(const Vec3& c, double r) { return {c, r, {0, 1, 2, 3}}; }

TEST(ClassifyByGrid, SpheresTakeTheSignOfTheLevelSetWhereItIsClear) {
    init_openvdb();
    // A level set of a ball of radius 10 (voxel 0.5, a 3-voxel half band), centre (1, 2, 3).
    const double R = 10, v = 0.5;
    const Vec3 o(1, 2, 3);
    const VolumeGrid volume = default_volume(
        openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(float(R), openvdb::Vec3f(1, 2, 3), float(v), 3.0f));
    std::mt19937 rng(4);
    std::uniform_real_distribution<double> u(-1, 1), radius(0.01, 3.0);
    std::vector<DelaunaySphere> spheres;
    std::vector<std::uint8_t> expected;
    while (spheres.size() < 5000) {
        const Vec3 d = Vec3(u(rng), u(rng), u(rng));
        if (d.norm() < 1e-3) continue;
        // Centres from deep inside to beyond the band, away from the surface by over a voxel.
        const double at = R + 2.5 * R * u(rng) * 0.5;
        if (std::abs(at - R) < 1.5 * v) continue;
        spheres.push_back(sphere_at(o + at * d.normalized(), radius(rng)));
        expected.push_back(at < R ? 1 : 0);
    }
    EXPECT_EQ(classify_by_grid(spheres, volume), expected);
}

TEST(ClassifyByGrid, TheNearestHeldVoxelWinsOverTheInterpolatedValue) {
    init_openvdb();
    // One inside voxel (-1) at the origin, everything else outside (+1), voxel size 2.
    auto grid = openvdb::FloatGrid::create(1.0f);
    grid->setTransform(openvdb::math::Transform::createLinearTransform(2.0));
    grid->tree().setValue(openvdb::Coord(0, 0, 0), -1.0f);
    for (int a = 0; a < 3; ++a)
        for (int s : {-1, 1}) {
            openvdb::Coord c(0, 0, 0);
            c[a] = s;
            grid->tree().setValue(c, 1.0f);
        }
    VolumeGrid volume;
    volume.grid = grid;
    volume.threshold = 0.0f;
    volume.rule = InsideRule::Below;
    // Centre at 0.45 voxels along each axis: the trilinear value is
    // -0.55^3 + (1 - 0.55^3) > 0 (outside), but the voxel at the origin is 0.78 voxels away.
    const Vec3 c = 2.0 * Vec3(0.45, 0.45, 0.45);
    const double held = 2.0 * 0.8, not_held = 2.0 * 0.7;
    const std::vector<DelaunaySphere> spheres = {sphere_at(c, held), sphere_at(c, not_held),
                                                 sphere_at(Vec3::Zero(), 0.1),
                                                 sphere_at(Vec3(1e12, 0, 0), 1.0),  // beyond the index range
                                                 sphere_at(c, std::numeric_limits<double>::infinity())};
    EXPECT_EQ(classify_by_grid(spheres, volume), (std::vector<std::uint8_t>{1, 0, 1, 0, 0}));
    // A fog volume (inside above the threshold): the same spheres, the classes reversed
    // where the values decide, and far away still takes the background's class.
    volume.rule = InsideRule::Above;
    EXPECT_EQ(classify_by_grid(spheres, volume), (std::vector<std::uint8_t>{0, 1, 0, 1, 0}));
}

}  // namespace
}  // namespace uos
