// delaunay_spheres: each sphere passes through its four points and holds no other point
// (the empty-sphere property), checked by brute force on random points.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <random>

#include "uos/convert/internal/delaunay_spheres.h"
#include "uos/core/error.h"
#include "uos/core/progress.h"

namespace uos {
namespace {

TEST(DelaunaySpheres, EmptySpherePropertyOnRandomPoints) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-1, 1);
    std::vector<Vec3> pts(300);
    for (auto& p : pts) p = Vec3(u(rng), u(rng), u(rng));
    pts.push_back(pts[5]);  // a duplicate is merged, not a degenerate tetrahedron
    const auto spheres = delaunay_spheres(pts);
    ASSERT_GT(spheres.size(), 1000u);  // about 6.5 tetrahedra per point
    for (const auto& s : spheres) {
        ASSERT_TRUE(std::is_sorted(s.vertices.begin(), s.vertices.end()));
        for (auto v : s.vertices) {
            ASSERT_LT(v, 300u) << "the duplicate's larger index must not be used";
            ASSERT_NEAR((pts[v] - s.center).norm(), s.radius, 1e-9 * (1 + s.radius));
        }
        for (std::size_t q = 0; q < 300; ++q)
            ASSERT_GE((pts[q] - s.center).norm(), s.radius * (1 - 1e-9)) << "point " << q << " inside";
    }
}

TEST(DelaunaySpheres, SameSpheresInTheSameOrderEveryRun) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(0, 1);
    std::vector<Vec3> pts(5000);
    for (auto& p : pts) p = Vec3(u(rng), u(rng), u(rng));
    const auto a = delaunay_spheres(pts), b = delaunay_spheres(pts);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t k = 0; k < a.size(); ++k) {
        ASSERT_EQ(a[k].vertices, b[k].vertices);
        ASSERT_EQ(a[k].center, b[k].center);
        ASSERT_EQ(a[k].radius, b[k].radius);
    }
}

// Large inputs are inserted in interleaved chunks (with a progress report between): the
// triangulation must not depend on which points land in which chunk, even on a lattice, where
// every cell is degenerate (8 cospherical points). The progress sees each chunk.
TEST(DelaunaySpheres, ALatticeGivesTheSameCellsInAnyOrder) {
    std::vector<Vec3> pts;
    for (int i = 0; i < 60; ++i)
        for (int j = 0; j < 60; ++j)
            for (int k = 0; k < 60; ++k) pts.emplace_back(i, j, k);
    std::vector<std::uint32_t> perm(pts.size());
    for (std::uint32_t i = 0; i < perm.size(); ++i) perm[i] = i;
    std::shuffle(perm.begin(), perm.end(), std::mt19937(5));
    std::vector<Vec3> shuffled(pts.size());
    for (std::size_t i = 0; i < perm.size(); ++i) shuffled[i] = pts[perm[i]];
    std::size_t reports = 0;
    const Progress progress([&](const std::string& stage, double) {
        reports += stage == "delaunay";
        return true;
    });
    const auto a = delaunay_spheres(pts, progress);
    EXPECT_GE(reports, 3u);  // the start, and after each of at least 2 chunks
    const auto b = delaunay_spheres(shuffled);
    ASSERT_EQ(a.size(), b.size());
    std::vector<std::array<std::uint32_t, 4>> ca, cb;
    for (const auto& s : a) ca.push_back(s.vertices);
    for (const auto& s : b) {
        std::array<std::uint32_t, 4> v;
        for (int j = 0; j < 4; ++j) v[j] = perm[s.vertices[j]];
        std::sort(v.begin(), v.end());
        cb.push_back(v);
    }
    std::sort(ca.begin(), ca.end());
    std::sort(cb.begin(), cb.end());
    EXPECT_TRUE(ca == cb);
}

TEST(DelaunaySpheres, TooFewOrCoplanarPointsAreErrors) {
    EXPECT_THROW(delaunay_spheres({Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)}), Error);
    EXPECT_THROW(delaunay_spheres({Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(1, 1, 0), Vec3(2, 3, 0)}), Error);
    EXPECT_THROW(delaunay_spheres({Vec3(0, 0, 0), Vec3(0, 0, 0), Vec3(0, 0, 0), Vec3(0, 0, 0)}), Error);
}

}  // namespace
}  // namespace uos
