// Sphericity clustering (thesis 4.2.2): containment, sphericity of every cluster,
// monotone counts, on a dense model of a real mesh.
#include <gtest/gtest.h>

#include <CGAL/Min_sphere_of_spheres_d.h>
#include <CGAL/Min_sphere_of_spheres_d_traits_3.h>
#include <CGAL/Simple_cartesian.h>

#include <algorithm>
#include <numeric>
#include <random>

#include "test_support.h"
#include "uos/convert/convert.h"
#include "uos/core/error.h"
#include "uos/simplify/simplify_sphericity.h"

namespace uos {
namespace {

using test::dense_hand;


TEST(SphericityClustering, ContainsTheInputAndReachesSigma) {
    const auto& dense = dense_hand();
    for (double sigma : {0.97, 0.95}) {
        const auto r = cluster_by_sphericity(dense, sigma);
        ASSERT_EQ(r.cluster.size(), dense.size());
        ASSERT_LT(r.spheres.size(), dense.size() / 2);
        std::vector<double> largest(r.spheres.size(), 0.0);
        for (std::size_t i = 0; i < dense.size(); ++i) {
            const auto c = r.cluster[i];
            ASSERT_LT(c, r.spheres.size());
            const double reach = (dense.centers.row(Eigen::Index(i)) - r.spheres.centers.row(c)).norm() +
                                 dense.radii[Eigen::Index(i)];
            ASSERT_LE(reach, r.spheres.radii[c] * (1 + 1e-9)) << "sphere " << i << " sticks out of its cluster";
            largest[c] = std::max(largest[c], dense.radii[Eigen::Index(i)]);
        }
        for (std::size_t c = 0; c < largest.size(); ++c)
            ASSERT_GE(largest[c] / r.spheres.radii[Eigen::Index(c)], sigma * (1 - 1e-9)) << "cluster " << c;
        EXPECT_NEAR(r.added_error_bound, 2 * dense.radii.maxCoeff() * (1 - sigma) / sigma, 1e-12);
    }
}

TEST(SphericityClustering, CountNeverIncreasesWithSigma) {
    const auto& dense = dense_hand();
    std::size_t previous = 0;
    for (double sigma : {0.99, 0.97, 0.95, 0.93}) {
        const auto n = cluster_by_sphericity(dense, sigma).spheres.size();
        if (previous) EXPECT_LE(n, previous) << "sigma " << sigma;
        previous = n;
    }
}

TEST(SphericityClustering, SigmaOneKeepsDistinctSpheresAndBadSigmaIsAnError) {
    const auto s = make_sphere_set({Vec3(0, 0, 0), Vec3(3, 0, 0), Vec3(0.1, 0, 0)}, {1.0, 1.0, 0.5});
    const auto r = cluster_by_sphericity(s, 1.0);
    EXPECT_EQ(r.spheres.size(), 2u);  // the small sphere lies inside the first one
    EXPECT_EQ(r.cluster[2], r.cluster[0]);
    EXPECT_THROW(cluster_by_sphericity(s, 0.0), Error);
    EXPECT_THROW(cluster_by_sphericity(s, 1.5), Error);
}

}  // namespace
}  // namespace uos

namespace uos {
namespace {

/// The algorithm of thesis 4.2.2 written plainly: Min_sphere_of_spheres_d over all
/// candidates for every trial removal. The library's working-set version must agree.
std::vector<std::uint32_t> reference_clusters(const SphereSet& s, double sigma) {
    using Kr = CGAL::Simple_cartesian<double>;
    using Traits = CGAL::Min_sphere_of_spheres_d_traits_3<Kr, double>;
    using Ms = CGAL::Min_sphere_of_spheres_d<Traits>;
    const std::size_t n = s.size();
    std::vector<std::size_t> order(n);
    std::iota(order.begin(), order.end(), std::size_t(0));
    std::stable_sort(order.begin(), order.end(), [&](auto a, auto b) { return s.radii[Eigen::Index(a)] > s.radii[Eigen::Index(b)]; });
    std::vector<std::uint32_t> cluster(n, std::uint32_t(-1));
    std::uint32_t next = 0;
    auto ball = [&](std::size_t i) {
        const auto c = s.centers.row(Eigen::Index(i));
        return Traits::Sphere(Kr::Point_3(c(0), c(1), c(2)), s.radii[Eigen::Index(i)]);
    };
    auto radius_of = [&](const std::vector<std::size_t>& m) {
        std::vector<Traits::Sphere> b;
        for (auto i : m) b.push_back(ball(i));
        Ms ms(b.begin(), b.end());
        std::vector<std::size_t> support;
        for (auto it = ms.support_begin(); it != ms.support_end(); ++it)
            for (auto i : m)
                if (ball(i) == *it) { support.push_back(i); break; }
        return std::make_pair(double(ms.radius()), support);
    };
    for (auto a : order) {
        if (cluster[a] != std::uint32_t(-1)) continue;
        const double ra = s.radii[Eigen::Index(a)], rb = ra * (2 / sigma - 1);
        std::vector<std::size_t> m{a};
        for (std::size_t i = 0; i < n; ++i)
            if (i != a && cluster[i] == std::uint32_t(-1) &&
                (s.centers.row(Eigen::Index(i)) - s.centers.row(Eigen::Index(a))).norm() + s.radii[Eigen::Index(i)] <= rb)
                m.push_back(i);
        auto [rc, support] = radius_of(m);
        while (ra < sigma * rc) {
            double best = 1e300;
            std::size_t drop = 0;
            for (auto k : support) {
                if (k == a) continue;
                std::vector<std::size_t> t;
                for (auto i : m) if (i != k) t.push_back(i);
                const double r = radius_of(t).first;
                if (r < best * (1 - 1e-12)) { best = r; drop = k; }
            }
            m.erase(std::find(m.begin(), m.end(), drop));
            std::tie(rc, support) = radius_of(m);
        }
        for (auto i : m) cluster[i] = next;
        ++next;
    }
    return cluster;
}

TEST(SphericityClustering, WorkingSetAgreesWithThePlainAlgorithm) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> pos(0, 4), rad(0.2, 1.0);
    std::vector<Vec3> c;
    std::vector<double> r;
    for (int i = 0; i < 2000; ++i) {
        c.emplace_back(pos(rng), pos(rng), pos(rng) * 0.3);
        r.push_back(rad(rng));
    }
    const auto s = make_sphere_set(c, r);
    for (double sigma : {0.97, 0.9, 0.8}) {
        const auto fast = cluster_by_sphericity(s, sigma);
        const auto plain = reference_clusters(s, sigma);
        ASSERT_EQ(fast.cluster, plain) << "sigma " << sigma;
    }
}

TEST(SphericityClustering, ToleranceBoundsTheReachOfEveryCluster) {
    const auto& dense = dense_hand();
    const double eps = 0.02 * dense.radii.maxCoeff();
    const auto r = cluster_by_tolerance(dense, eps);
    ASSERT_LT(r.spheres.size(), dense.size());
    EXPECT_EQ(r.added_error_bound, eps);
    // Each cluster sphere contains its largest member a and reaches at most eps beyond it.
    std::vector<std::size_t> largest(r.spheres.size(), std::size_t(-1));
    for (std::size_t i = 0; i < dense.size(); ++i) {
        auto& l = largest[r.cluster[i]];
        if (l == std::size_t(-1) || dense.radii[Eigen::Index(i)] > dense.radii[Eigen::Index(l)]) l = i;
    }
    for (std::size_t k = 0; k < r.spheres.size(); ++k) {
        const auto a = Eigen::Index(largest[k]);
        const double beyond = (r.spheres.centers.row(Eigen::Index(k)) - dense.centers.row(a)).norm() +
                              r.spheres.radii[Eigen::Index(k)] - dense.radii[a];
        ASSERT_LE(beyond, eps * (1 + 1e-9)) << "cluster " << k;
    }
}

TEST(SphericityClustering, HundredThousandIdenticalSpheresAreOneCluster) {
    // Issue 14: CGAL's Kd_tree split off one repeated point per level, so 100,000 identical
    // spheres overflowed the stack (and 20,000 took seconds). Copies are merged first.
    const std::size_t n = 100000;
    const SphereSet s = make_sphere_set(std::vector<Vec3>(n, Vec3(1, 2, 3)), std::vector<double>(n, 0.5));
    for (double sigma : {0.95, 1.0}) {
        const auto r = cluster_by_sphericity(s, sigma);
        ASSERT_EQ(r.spheres.size(), 1u) << "sigma " << sigma;
        EXPECT_EQ(r.spheres.centers.row(0), s.centers.row(0));
        EXPECT_EQ(r.spheres.radii[0], 0.5);
        EXPECT_EQ(r.cluster, std::vector<std::uint32_t>(n, 0));
    }
    const auto t = cluster_by_tolerance(s, 0.0);
    ASSERT_EQ(t.spheres.size(), 1u);
    EXPECT_EQ(t.cluster, std::vector<std::uint32_t>(n, 0));
}

TEST(SphericityClustering, ConcentricSpheresJoinTheLargestOnesCluster) {
    // Two far apart groups: each a sphere, copies of it and smaller concentric ones.
    std::vector<Vec3> c;
    std::vector<double> r;
    for (int g = 0; g < 2; ++g)
        for (int k = 0; k < 500; ++k) {
            c.emplace_back(10.0 * g, 0, 0);
            r.push_back(k % 2 ? 1.0 : 0.2 + 0.001 * k);
        }
    const SphereSet s = make_sphere_set(c, r);
    const auto res = cluster_by_sphericity(s, 1.0);
    ASSERT_EQ(res.spheres.size(), 2u);
    for (std::size_t i = 0; i < s.size(); ++i) {
        const auto k = Eigen::Index(res.cluster[i]);
        EXPECT_EQ(res.spheres.centers.row(k), s.centers.row(Eigen::Index(i))) << i;
        EXPECT_EQ(res.spheres.radii[k], 1.0) << i;
    }
}

TEST(SphericityClustering, NearlyIdenticalSpheresStayApartAtSphericityOne) {
    // 20,000 spheres within 1e-12 of one point: distinct, so sphericity 1 keeps them all
    // (each cluster is its sphere: none holds another), and any lower sphericity gives one.
    // The search for candidates is bounded by r_b - r_min, so this takes no n^2 scan.
    std::mt19937 rng(9);
    std::uniform_real_distribution<double> u(-1e-12, 1e-12);
    const std::size_t n = 20000;
    std::vector<Vec3> c;
    for (std::size_t i = 0; i < n; ++i) c.push_back(Vec3(1, 2, 3) + Vec3(u(rng), u(rng), u(rng)));
    const SphereSet s = make_sphere_set(c, std::vector<double>(n, 0.5));
    const auto all = cluster_by_sphericity(s, 1.0);
    EXPECT_GE(all.spheres.size(), n - n / 100);  // all but copies made by rounding
    const auto one = cluster_by_sphericity(s, 0.95);
    ASSERT_EQ(one.spheres.size(), 1u);
    for (std::size_t i = 0; i < n; ++i)
        ASSERT_LE((s.centers.row(Eigen::Index(i)) - one.spheres.centers.row(0)).norm() + 0.5,
                  one.spheres.radii[0] + 1e-10 * (0.5 + Vec3(1, 2, 3).norm()));  // the clustering's rounding allowance
}

}  // namespace
}  // namespace uos
