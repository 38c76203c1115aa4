// classify_by_normals: the four-dot-product test keeps a Delaunay sphere when its four points
// all see its outside; on a densely sampled convex solid that keeps inside spheres only.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "uos/convert/internal/classify_by_normals.h"

namespace uos {
namespace {

TEST(ClassifyByNormals, EachOfTheFourDotProductsDecides) {
    // One sphere at the origin with its points on the axes; directions pointing outwards
    // pass, and turning any one of them (or zeroing it) fails the sphere.
    const std::vector<Vec3> points = {Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1), Vec3(-1, 0, 0)};
    const std::vector<DelaunaySphere> spheres = {{Vec3::Zero(), 1.0, {0, 1, 2, 3}}};
    EXPECT_EQ(classify_by_normals(spheres, points, points), (std::vector<std::uint8_t>{1}));
    for (int k = 0; k < 4; ++k) {
        std::vector<Vec3> d = points;
        d[k] = -d[k];
        EXPECT_EQ(classify_by_normals(spheres, points, d)[0], 0) << k;
        d[k] = Vec3::Zero();
        EXPECT_EQ(classify_by_normals(spheres, points, d)[0], 0) << k;
        d[k] = Vec3(0, 0, 0) + 1e-300 * points[k];  // tiny but positive still sees the outside
        EXPECT_EQ(classify_by_normals(spheres, points, d)[0], 1) << k;
    }
    // A degenerate tetrahedron's sphere (infinite radius) is never kept.
    const std::vector<DelaunaySphere> flat = {{Vec3::Zero(), std::numeric_limits<double>::infinity(), {0, 1, 2, 3}}};
    EXPECT_EQ(classify_by_normals(flat, points, points)[0], 0);
    EXPECT_TRUE(classify_by_normals({}, points, points).empty());
}

TEST(ClassifyByNormals, KeepsTheInsideSpheresOfASampledEllipsoid) {
    // Points on an ellipsoid with outward normals: every kept sphere's centre is inside, and
    // kept spheres stay within the ellipsoid up to the sampling's reach (thesis 3.3.1).
    const Vec3 axes(1.0, 0.7, 0.5);
    std::vector<Vec3> points, normals;
    const int n = 4000;
    const double golden = M_PI * (3.0 - std::sqrt(5.0));
    for (int i = 0; i < n; ++i) {  // a Fibonacci sphere, stretched
        const double z = 1.0 - 2.0 * (i + 0.5) / n, r = std::sqrt(1.0 - z * z), t = golden * i;
        const Vec3 u(r * std::cos(t), r * std::sin(t), z);
        points.push_back(u.cwiseProduct(axes));
        normals.push_back(u.cwiseQuotient(axes).normalized());
    }
    const auto spheres = delaunay_spheres(points);
    const auto inside = classify_by_normals(spheres, points, normals);
    ASSERT_EQ(inside.size(), spheres.size());
    const auto implicit = [&](const Vec3& p) { return p.cwiseQuotient(axes).squaredNorm(); };
    std::size_t kept = 0, kept_inside = 0, inside_centres = 0;
    double worst_centre = 0, worst_reach = 0;
    for (std::size_t k = 0; k < spheres.size(); ++k) {
        const bool centre_inside = std::isfinite(spheres[k].radius) && implicit(spheres[k].center) < 1.0;
        inside_centres += centre_inside;
        if (!inside[k]) continue;
        ++kept;
        kept_inside += centre_inside;
        worst_centre = std::max(worst_centre, implicit(spheres[k].center));
        // How far the sphere pokes out, along its centre's direction from the origin.
        const Vec3 c = spheres[k].center;
        const Vec3 far = c + spheres[k].radius * (c.norm() > 0 ? c.normalized() : Vec3::UnitX());
        worst_reach = std::max(worst_reach, std::sqrt(implicit(far)) - 1.0);
    }
    // On a convex surface a point p seen along its outward normal n has (p - c) . n > 0 for
    // every c inside: each sphere with its centre inside is kept. Spheres whose centres lie
    // outside pass only when the centre is within the thin gap between the surface and its
    // points' tangent planes (about spacing^2 / curvature radius; samples ~0.04 apart).
    EXPECT_EQ(kept_inside, inside_centres);
    EXPECT_GT(kept, spheres.size() / 2);
    EXPECT_LT(kept - kept_inside, kept / 1000);
    EXPECT_LT(worst_centre, 1.005);
    EXPECT_LT(worst_reach, 0.08);  // two sample spacings
}

}  // namespace
}  // namespace uos
