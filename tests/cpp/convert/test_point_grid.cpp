// The budget fit's point grid (native/src/convert/point_grid.h, internal): a ball query visits
// and counts exactly the points a brute-force distance test finds, for balls of every size,
// inside and outside the points' box, and for points lying exactly on the ball's sphere.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

#include "convert/point_grid.h"

namespace uos::detail {
namespace {

std::vector<std::uint32_t> brute_in_ball(const std::vector<Vec3>& points, const Vec3& c, double radius) {
    std::vector<std::uint32_t> out;
    for (std::size_t i = 0; i < points.size(); ++i)
        if ((points[i] - c).squaredNorm() <= radius * radius) out.push_back(std::uint32_t(i));
    return out;
}

void expect_same_as_brute(const PointGrid& grid, const std::vector<Vec3>& points, const Vec3& c, double radius) {
    const auto want = brute_in_ball(points, c, radius);
    std::vector<std::uint32_t> got;
    grid.for_each_in_ball(c, radius, [&](std::uint32_t i) { got.push_back(i); });
    std::sort(got.begin(), got.end());
    EXPECT_EQ(got, want) << "ball at " << c.transpose() << " radius " << radius;
    EXPECT_EQ(grid.count_in_ball(c, radius), want.size()) << "ball at " << c.transpose() << " radius " << radius;
}

TEST(PointGrid, BallQueriesMatchBruteForce) {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::vector<Vec3> points;
    for (int i = 0; i < 4000; ++i) points.emplace_back(u(rng), 0.5 * u(rng), 0.25 * u(rng));
    for (int i = 0; i < 1000; ++i) points.emplace_back(0.3 + 0.01 * u(rng), 0.01 * u(rng), 0.01 * u(rng));  // a cluster
    for (double cell : {0.02, 0.1, 0.5, 5.0}) {
        const PointGrid grid(points, cell);
        std::size_t holding_all = 0;
        for (int q = 0; q < 200; ++q) {
            const Vec3 c(1.5 * u(rng), 1.5 * u(rng), 1.5 * u(rng));
            const double radius = std::pow(10.0, -2.5 + 3.0 * (0.5 + 0.5 * u(rng)));  // 0.003 .. 3
            expect_same_as_brute(grid, points, c, radius);
            holding_all += grid.count_in_ball(c, radius) == points.size();
        }
        expect_same_as_brute(grid, points, Vec3(0.3, 0, 0), 0.0);  // a zero radius
        expect_same_as_brute(grid, points, Vec3(9, 9, 9), 1.0);    // wholly outside the box
        expect_same_as_brute(grid, points, Vec3::Zero(), 10.0);    // holding everything
        EXPECT_GT(holding_all, 0u) << "cell " << cell;  // some random balls hold every point: whole cells counted
    }
}

TEST(PointGrid, PointsOnTheSphereCountAsInside) {
    // Integer lattice points and integer radii: |p - c|^2 == r^2 holds exactly for many of them,
    // and cells 1 wide put points on the cell boundaries too.
    std::vector<Vec3> points;
    for (int x = -6; x <= 6; ++x)
        for (int y = -6; y <= 6; ++y)
            for (int z = -6; z <= 6; ++z) points.emplace_back(x, y, z);
    for (double cell : {1.0, 0.5, 3.0}) {
        const PointGrid grid(points, cell);
        for (double radius : {1.0, 2.0, 3.0, 5.0, 7.0, 9.0})
            for (const Vec3& c : {Vec3(0, 0, 0), Vec3(1, -2, 3), Vec3(-6, -6, -6), Vec3(0.5, 0.5, 0.5)})
                expect_same_as_brute(grid, points, c, radius);
    }
}

}  // namespace
}  // namespace uos::detail
