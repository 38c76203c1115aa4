// delaunay_spheres: each sphere passes through its four points and holds no other point
// (the empty-sphere property), checked by brute force on random points.
#include <gtest/gtest.h>

#include <random>

#include "uos/delaunay_spheres.h"
#include "uos/error.h"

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

TEST(DelaunaySpheres, TooFewOrCoplanarPointsAreErrors) {
    EXPECT_THROW(delaunay_spheres({Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)}), Error);
    EXPECT_THROW(delaunay_spheres({Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(1, 1, 0), Vec3(2, 3, 0)}), Error);
    EXPECT_THROW(delaunay_spheres({Vec3(0, 0, 0), Vec3(0, 0, 0), Vec3(0, 0, 0), Vec3(0, 0, 0)}), Error);
}

}  // namespace
}  // namespace uos
