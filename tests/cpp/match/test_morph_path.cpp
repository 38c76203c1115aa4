// Straight and screw-arc paths of sphere centres.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <random>

#include "uos/match/internal/morph_path.h"

using namespace uos;

TEST(MorphPath, StraightLineIsLinearInTime) {
    const Vec3 a(1, 2, 3), b(-2, 0, 7);
    const MorphPath p = straight_path(a, b);
    for (double t : {0.0, 0.25, 0.5, 1.0}) EXPECT_LT((point_on_path(p, a, t) - (a + t * (b - a))).norm(), 1e-12);
    EXPECT_LT((point_on_path(straight_path(a, a), a, 0.5) - a).norm(), 1e-15);
}

TEST(MorphPath, ArcEndsAtBothPointsForAnyRotation) {
    std::mt19937 rng(9);
    std::normal_distribution<double> g;
    for (int trial = 0; trial < 500; ++trial) {
        const Vec3 a(g(rng), g(rng), g(rng)), b(g(rng), g(rng), g(rng));
        const Eigen::Matrix3d r = Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized().toRotationMatrix();
        const MorphPath p = arc_path(a, b, r);
        EXPECT_LT((point_on_path(p, a, 0.0) - a).norm(), 1e-12);
        EXPECT_LT((point_on_path(p, a, 1.0) - b).norm(), 1e-9) << "trial " << trial;
        EXPECT_NEAR(p.angle, Eigen::AngleAxisd(r).angle(), 1e-9);
    }
}

TEST(MorphPath, ArcPerpendicularToTheAxisIsACircle) {
    // A quarter turn about z taking (1, 0, 0) to (0, 1, 0): the circle about the origin.
    const Vec3 a(1, 0, 0), b(0, 1, 0);
    const MorphPath p = arc_path(a, b, Eigen::AngleAxisd(M_PI / 2, Vec3::UnitZ()).toRotationMatrix());
    EXPECT_NEAR(p.pitch, 0.0, 1e-12);
    EXPECT_LT(p.center.norm(), 1e-12);
    for (double t = 0; t <= 1.0; t += 0.125) EXPECT_NEAR(point_on_path(p, a, t).norm(), 1.0, 1e-12);
    EXPECT_LT((point_on_path(p, a, 0.5) - Vec3(std::sqrt(0.5), std::sqrt(0.5), 0)).norm(), 1e-12);
    // No rotation: the straight line.
    const MorphPath s = arc_path(a, b, Eigen::Matrix3d::Identity());
    EXPECT_EQ(s.angle, 0.0);
    EXPECT_LT((point_on_path(s, a, 0.5) - 0.5 * (a + b)).norm(), 1e-12);
}
