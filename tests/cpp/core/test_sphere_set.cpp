// Sphere-set helpers: merging spheres that share a centre or lie within a tolerance of a
// larger one (what every spatial structure is built on, issue 14: identical inputs).
#include <gtest/gtest.h>

#include <random>

#include "uos/core/error.h"
#include "uos/core/sphere_set.h"

using namespace uos;

TEST(MergeConcentric, KeepsTheLargestSphereOfEachCentreInInputOrder) {
    // 0 and 2 are copies, 3 is concentric with them and larger, 1 and 4 stand alone.
    const SphereSet s = make_sphere_set({Vec3(1, 2, 3), Vec3(0, 0, 0), Vec3(1, 2, 3), Vec3(1, 2, 3), Vec3(-0.0, 0, 5)},
                                        {0.5, 1.0, 0.5, 0.7, 2.0});
    std::vector<std::uint32_t> rep;
    const SphereSet m = merge_concentric(s, &rep);
    ASSERT_EQ(m.size(), 3u);
    EXPECT_EQ(m.centers.row(0), s.centers.row(1));
    EXPECT_EQ(m.radii[0], 1.0);
    EXPECT_EQ(m.centers.row(1), s.centers.row(3));
    EXPECT_EQ(m.radii[1], 0.7);
    EXPECT_EQ(m.radii[2], 2.0);
    EXPECT_EQ(rep, (std::vector<std::uint32_t>{1, 0, 1, 1, 2}));
}

TEST(MergeConcentric, HundredThousandCopiesAreOneSphere) {
    const std::size_t n = 100000;
    const SphereSet s = make_sphere_set(std::vector<Vec3>(n, Vec3(1, 2, 3)), std::vector<double>(n, 0.5));
    std::vector<std::uint32_t> rep;
    const SphereSet m = merge_concentric(s, &rep);
    ASSERT_EQ(m.size(), 1u);
    EXPECT_EQ(m.centers.row(0), s.centers.row(0));
    EXPECT_EQ(m.radii[0], 0.5);
    EXPECT_EQ(rep, std::vector<std::uint32_t>(n, 0));
}

TEST(MergeConcentric, DistinctCentresAreKeptAsTheyAre) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(-1, 1);
    std::vector<Vec3> c;
    std::vector<double> r;
    for (int i = 0; i < 500; ++i) {
        c.emplace_back(u(rng), u(rng), u(rng));
        r.push_back(0.1 + 0.05 * u(rng));
    }
    const SphereSet s = make_sphere_set(c, r);
    const SphereSet m = merge_concentric(s);
    ASSERT_EQ(m.size(), s.size());
    EXPECT_EQ(m.centers, s.centers);
    EXPECT_EQ(m.radii, s.radii);
}

TEST(MergeWithin, EveryDroppedSphereLiesInAKeptOneGrownByTheTolerance) {
    // Clusters of nearly identical spheres (1e-3 apart) among scattered ones.
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(-1, 1);
    std::vector<Vec3> c;
    std::vector<double> r;
    for (int k = 0; k < 20; ++k) {
        const Vec3 centre(5 * u(rng), 5 * u(rng), 5 * u(rng));
        const double radius = 0.3 + 0.2 * u(rng);
        for (int i = 0; i < 50; ++i) {
            c.push_back(centre + 1e-3 * Vec3(u(rng), u(rng), u(rng)));
            r.push_back(radius + 1e-3 * u(rng));
        }
    }
    const SphereSet s = make_sphere_set(c, r);
    const double tol = 0.01;
    std::vector<std::uint32_t> kept;
    const SphereSet m = merge_within(s, tol, &kept);
    ASSERT_EQ(kept.size(), m.size());
    EXPECT_LE(m.size(), 20u * 8u);  // a cluster straddles at most 8 cells
    EXPECT_GE(m.size(), 20u);
    std::vector<char> is_kept(s.size(), 0);
    for (std::size_t k = 0; k < kept.size(); ++k) {
        ASSERT_LT(kept[k], s.size());
        if (k) EXPECT_LT(kept[k - 1], kept[k]);  // input order
        EXPECT_EQ(m.centers.row(Eigen::Index(k)), s.centers.row(kept[k]));
        EXPECT_EQ(m.radii[Eigen::Index(k)], s.radii[kept[k]]);
        is_kept[kept[k]] = 1;
    }
    for (Eigen::Index i = 0; i < s.radii.size(); ++i) {
        if (is_kept[std::size_t(i)]) continue;
        bool covered = false;
        for (Eigen::Index j = 0; j < m.radii.size() && !covered; ++j)
            covered = (s.centers.row(i) - m.centers.row(j)).norm() + s.radii[i] <= m.radii[j] + tol;
        EXPECT_TRUE(covered) << "sphere " << i;
    }
}

TEST(MergeWithin, ZeroToleranceOrDistinctSpheresKeepAll) {
    const SphereSet s = make_sphere_set({Vec3(0, 0, 0), Vec3(0, 0, 0), Vec3(1, 0, 0)}, {1.0, 1.0, 0.5});
    std::vector<std::uint32_t> kept;
    EXPECT_EQ(merge_within(s, 0.0, &kept).size(), 3u);
    EXPECT_EQ(kept, (std::vector<std::uint32_t>{0, 1, 2}));
    EXPECT_EQ(merge_within(s, 1e-9, &kept).size(), 2u);  // the copy goes
    EXPECT_EQ(kept, (std::vector<std::uint32_t>{0, 2}));
}
