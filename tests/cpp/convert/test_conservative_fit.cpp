// The conservative fit's pieces (native/src/convert/conservative_fit.h, internal): the lattice
// samples' covering radius, the growth that makes every sample held, the power-diagram hole
// certificate, and the whole pass on a cube: checked against brute force and dense points.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "convert/conservative_fit.h"
#include "test_sampling.h"
#include "test_support.h"
#include "uos/convert/internal/primitive_meshes.h"

namespace uos::detail {
namespace {

/// Distance from @p p to the nearest of @p samples (brute force).
double nearest_sample(const Vec3& p, const std::vector<Vec3>& samples) {
    double best = std::numeric_limits<double>::infinity();
    for (const auto& s : samples) best = std::min(best, (p - s).squaredNorm());
    return std::sqrt(best);
}

/// How far @p p lies outside the union of @p balls (< 0: inside), brute force.
double outside_union(const Vec3& p, const std::vector<Ball>& balls) {
    double best = std::numeric_limits<double>::infinity();
    for (const auto& b : balls) best = std::min(best, (p - b.c).norm() - b.r);
    return best;
}

/// Eight balls of radius @p r on the corners of the cube [-1, 1]^3.
std::vector<Ball> corner_balls(double r) {
    std::vector<Ball> balls;
    for (int i = 0; i < 8; ++i) balls.push_back({Vec3(i & 1 ? 1 : -1, i & 2 ? 1 : -1, i & 4 ? 1 : -1), r});
    return balls;
}

TEST(ConservativeFit, LatticeSamplesCoverTheSurfaceWithinTheirRadius) {
    // Long thin triangles (a box of 2 x 0.3 x 0.05) and the hand's small ones.
    for (const TriangleMesh& mesh : {box_mesh(Vec3(2.0, 0.3, 0.05)), test::hand_mesh()}) {
        Vec3 lo, hi;
        mesh_bounds(mesh, lo, hi);
        const double radius = (hi - lo).norm() / 200.0;
        const auto samples = covering_surface_samples(mesh, radius);
        ASSERT_GT(samples.size(), mesh.vertices.size() / 2);
        // Every vertex is a sample; random surface points are within the radius of one.
        for (const auto& v : mesh.vertices) ASSERT_LT(nearest_sample(v, samples), 1e-12 * radius);
        double worst = 0;
        for (const auto& p : test::surface_samples(mesh, 2000, 17u)) worst = std::max(worst, nearest_sample(p, samples));
        EXPECT_LE(worst, radius) << "a surface point lies " << worst / radius << " covering radii from every sample";
        // The lattice is not needlessly dense: the bound is nearly met somewhere.
        EXPECT_GT(worst, 0.2 * radius);
    }
}

TEST(ConservativeFit, GrowToCoverHoldsEverySampleWithTheSlack) {
    const TriangleMesh cube = box_mesh(Vec3(2.0, 2.0, 2.0));
    const double slack = 0.01;
    const auto samples = covering_surface_samples(cube, slack);
    auto balls = corner_balls(0.5);  // far from covering the faces' middles
    const auto before = balls;
    grow_to_cover(balls, samples, slack);
    ASSERT_EQ(balls.size(), before.size());
    for (std::size_t j = 0; j < balls.size(); ++j) {
        EXPECT_EQ(balls[j].c, before[j].c) << "growth moves no centre";
        EXPECT_GE(balls[j].r, before[j].r) << "growth shrinks no ball below where it started";
    }
    double worst = -std::numeric_limits<double>::infinity();
    for (const auto& s : samples) worst = std::max(worst, outside_union(s, balls));
    EXPECT_LE(worst, -slack * (1 - 1e-9)) << "a sample is held by less than the slack";
    // Symmetric input, symmetric need: each corner ball reaches the face centres' distance
    // (sqrt 2) plus the slack, and not much more.
    for (const auto& b : balls) EXPECT_NEAR(b.r, std::sqrt(2.0) + slack, 0.05);
}

TEST(ConservativeFit, PowerVerticesFindTheHoleInTheMiddle) {
    const TriangleMesh cube = box_mesh(Vec3(2.0, 2.0, 2.0));
    const MeshDistance dist(cube);
    // Radius 1.5 covers the whole surface (face centres are sqrt 2 from the corners) but not
    // the centre (sqrt 3 away): a cavity the surface samples cannot see.
    const auto holes = uncovered_power_vertices_inside(corner_balls(1.5), dist);
    ASSERT_FALSE(holes.empty()) << "the empty centre of the cube is not found";
    for (const auto& h : holes) {
        EXPECT_LT(dist.signed_distance(h.x), 0.0) << "a reported hole is outside the solid";
        EXPECT_GT(outside_union(h.x, corner_balls(1.5)), 0.0) << "a reported hole is inside a ball";
        // Its cell's balls are the nearest in power distance (all equal here).
        for (std::uint32_t j : h.balls) EXPECT_NEAR((h.x - corner_balls(1.5)[j].c).norm(), std::sqrt(3.0), 1e-9);
    }
    double nearest_centre = std::numeric_limits<double>::infinity();
    for (const auto& h : holes) nearest_centre = std::min(nearest_centre, h.x.norm());
    EXPECT_LT(nearest_centre, 1e-6);
    // Radius 1.8 > sqrt 3: no hole.
    EXPECT_TRUE(uncovered_power_vertices_inside(corner_balls(1.8), dist).empty());
}

TEST(ConservativeFit, TheWholePassContainsTheCubeAndSaysSo) {
    const TriangleMesh cube = box_mesh(Vec3(2.0, 2.0, 2.0));
    const MeshDistance dist(cube);
    const double diag = std::sqrt(12.0);
    // Start from balls that hold neither the faces nor the centre.
    const auto fit = conservative_fit(cube, dist, corner_balls(0.5), 0.02, diag, {});
    ASSERT_EQ(fit.balls.size(), 8u);
    EXPECT_TRUE(fit.certified);
    EXPECT_LE(fit.worst_gap, 1e-9 * diag);
    EXPECT_DOUBLE_EQ(fit.covering_radius, diag / 1000.0);
    // Independent dense check: a grid through the solid and random surface points.
    std::size_t outside = 0, checked = 0;
    for (int i = 0; i <= 20; ++i)
        for (int j = 0; j <= 20; ++j)
            for (int k = 0; k <= 20; ++k) {
                const Vec3 p = Vec3(i, j, k) / 10.0 - Vec3::Ones();
                ++checked;
                outside += outside_union(p, fit.balls) > 1e-12;
            }
    for (const auto& p : test::surface_samples(cube, 20000, 5u)) {
        ++checked;
        outside += outside_union(p, fit.balls) > 1e-12;
    }
    EXPECT_EQ(outside, 0u) << outside << " of " << checked << " points of the solid are outside the union";
    // The reported protrusion is what the union reaches outside the cube: a corner ball
    // reaching the face centres sticks out of the corner by about r - 0 = r (its centre is
    // on the corner), so by at least sqrt 2 - and it must say so, not less.
    double far = 0;
    for (const auto& b : fit.balls) {
        // The point of the ball farthest out along the corner's diagonal.
        const Vec3 p = b.c + b.r * b.c.normalized();
        far = std::max(far, (p.cwiseAbs() - Vec3::Ones()).cwiseMax(0.0).norm());
    }
    EXPECT_GT(fit.worst_protrusion, 0.95 * far);
    EXPECT_LT(fit.worst_protrusion, 1.01 * far);
}

}  // namespace
}  // namespace uos::detail
