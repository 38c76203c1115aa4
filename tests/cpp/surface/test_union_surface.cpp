// union_surface: samples lie on the union's boundary (on some sphere, inside none), and
// UnionIndex agrees with brute force.
#include <gtest/gtest.h>

#include <random>

#include "uos/surface/union_surface.h"

namespace uos {
namespace {

SphereSet random_spheres(int n, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1, 1), r(0.01, 0.4);
    std::vector<Vec3> c(n);
    std::vector<double> rad(n);
    for (int i = 0; i < n; ++i) {
        c[i] = Vec3(u(rng), u(rng), u(rng));
        rad[i] = r(rng) * r(rng) * 3;  // radii over two orders of magnitude
    }
    return make_sphere_set(c, rad);
}

double brute_depth(const SphereSet& s, const Vec3& p) {
    double best = -1e300;
    for (Eigen::Index i = 0; i < s.radii.size(); ++i)
        best = std::max(best, s.radii[i] - (p - s.centers.row(i).transpose()).norm());
    return best;
}

TEST(UnionIndex, AgreesWithBruteForce) {
    const auto s = random_spheres(400, 1);
    const UnionIndex index(s);
    std::mt19937 rng(2);
    std::uniform_real_distribution<double> u(-1.3, 1.3);
    for (int k = 0; k < 20000; ++k) {
        const Vec3 p(u(rng), u(rng), u(rng));
        const double b = brute_depth(s, p);
        ASSERT_EQ(index.inside(p), b > 0) << p.transpose();
        if (b > 0) ASSERT_DOUBLE_EQ(index.depth(p), b);
    }
}

TEST(UnionSurface, SamplesAreOnTheBoundary) {
    const auto s = random_spheres(60, 4);
    const auto samples = sample_union_surface(s, 0.02);
    ASSERT_GT(samples.size(), 1000u);
    for (const auto& q : samples) ASSERT_NEAR(brute_depth(s, q), 0.0, 1e-9);
}

TEST(UnionSurface, CopiesOfASphereAreSampledOnce) {
    // Copies hold none of each other's points strictly inside: each kept all its samples
    // and every lookup scanned every copy (100,000 copies hung `uos stats --mesh`).
    const std::size_t n = 100000;
    const auto one = sample_union_surface(make_sphere_set({Vec3(1, 2, 3)}, {0.5}), 0.05);
    std::vector<std::uint32_t> owners;
    std::vector<Vec3> c(n, Vec3(1, 2, 3));
    c[7] = Vec3(1, 2, 3 + 1e-12);  // and a nearly identical one
    const auto many = sample_union_surface(make_sphere_set(c, std::vector<double>(n, 0.5)), 0.05, &owners);
    ASSERT_EQ(many.size(), one.size());
    ASSERT_EQ(owners.size(), many.size());
    for (const auto o : owners) EXPECT_EQ(o, 0u);
}

TEST(UnionSurface, LoneSphereIsSampledEvenly) {
    const auto s = make_sphere_set({Vec3(1, 2, 3)}, {0.5});
    const double spacing = 0.05;
    const auto samples = sample_union_surface(s, spacing);
    EXPECT_NEAR(double(samples.size()), 4 * M_PI * 0.25 / (spacing * spacing), 1.0);
    // Every point of the sphere is within the spacing of a sample.
    std::mt19937 rng(5);
    std::normal_distribution<double> g;
    for (int k = 0; k < 500; ++k) {
        const Vec3 p = Vec3(1, 2, 3) + 0.5 * Vec3(g(rng), g(rng), g(rng)).normalized();
        double best = 1e9;
        for (const auto& q : samples) best = std::min(best, (p - q).norm());
        ASSERT_LT(best, spacing);
    }
}

}  // namespace
}  // namespace uos
