// Sphere features (thesis 6.3.3) and the spring-energy feature distance.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/SVD>

#include <algorithm>
#include <numeric>
#include <random>

#include "uos/core/error.h"
#include "uos/match/internal/power_neighbours.h"
#include "uos/match/sphere_features.h"

using namespace uos;

namespace {

Eigen::Matrix3d random_rotation(std::mt19937& rng) {
    std::normal_distribution<double> n;
    return Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized().toRotationMatrix();
}

SphereFeature random_feature(std::mt19937& rng) {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    SphereFeature f;
    f.present = int(rng() % 5);
    for (int k = 0; k < kFeatureArms; ++k) {
        if (k < f.present) {
            const double m = 1.0 + 0.9 * u(rng);
            f.arm[std::size_t(k)] = m * Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
            f.length[std::size_t(k)] = m;
        } else {
            f.arm[std::size_t(k)].setZero();
            f.length[std::size_t(k)] = missing_arm_length();
        }
    }
    return f;
}

/// The definition, slowly: every pairing, each with a Kabsch rotation by SVD.
double reference_distance(const SphereFeature& a, const SphereFeature& b) {
    std::array<int, 4> p{0, 1, 2, 3};
    double best = std::numeric_limits<double>::infinity();
    do {
        Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
        double fixed = 0.0;
        for (int k = 0; k < 4; ++k) {
            const int l = p[std::size_t(k)];
            const double lu = a.length[std::size_t(k)], lv = b.length[std::size_t(l)];
            if (k < a.present && l < b.present) {
                h += b.arm[std::size_t(l)] * a.arm[std::size_t(k)].transpose();
                fixed += lu * lu + lv * lv;
            } else {
                fixed += (lu - lv) * (lu - lv);
            }
        }
        Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
        Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
        if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0) d(2, 2) = -1;
        const Eigen::Matrix3d r = svd.matrixU() * d * svd.matrixV().transpose();
        double e = fixed;
        for (int k = 0; k < 4; ++k)
            if (k < a.present && p[std::size_t(k)] < b.present)
                e -= 2.0 * b.arm[std::size_t(p[std::size_t(k)])].dot(r * a.arm[std::size_t(k)]);
        best = std::min(best, e);
    } while (std::next_permutation(p.begin(), p.end()));
    return best;
}

}  // namespace

TEST(SphereFeatures, ChainOfEqualSpheresHasUnitArmsAlongTheChain) {
    // Three equal spheres on the x axis: power neighbours are consecutive ones, g = 0.
    const SphereSet s = make_sphere_set({Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 0, 0)}, {0.8, 0.8, 0.8});
    const auto n = power_neighbours(s);
    EXPECT_EQ(n[1], (std::vector<std::uint32_t>{0, 2}));
    const auto f = sphere_features(s);
    ASSERT_EQ(f[1].present, 2);
    for (int k = 0; k < 2; ++k) {
        EXPECT_NEAR(f[1].length[std::size_t(k)], 1.0, 1e-12);
        EXPECT_NEAR(std::abs(f[1].arm[std::size_t(k)].x()), 1.0, 1e-12);
    }
    EXPECT_EQ(f[0].present, 1);
    EXPECT_NEAR(f[0].length[1], missing_arm_length(), 1e-15);
    EXPECT_NEAR(missing_arm_length(), 1.0 - std::sqrt(0.5), 1e-15);
}

TEST(SphereFeatures, GradientMapsThroughOnePlusSinArctan) {
    // A small sphere beside a big one: g = (2 - 1) / 2 towards the big one.
    const SphereSet s = make_sphere_set({Vec3(0, 0, 0), Vec3(2, 0, 0)}, {1.0, 2.0});
    const auto f = sphere_features(s);
    ASSERT_EQ(f[0].present, 1);
    EXPECT_NEAR(f[0].length[0], 1.0 + std::sin(std::atan(0.5)), 1e-12);
    EXPECT_NEAR(f[1].length[0], 1.0 + std::sin(std::atan(-0.5)), 1e-12);
    EXPECT_NEAR(f[0].arm[0].x(), f[0].length[0], 1e-12);
    EXPECT_NEAR(f[1].arm[0].x(), -f[1].length[0], 1e-12);
}

TEST(SphereFeatures, KeepsTheFourLargestNeighbours) {
    // A centre sphere among six neighbours of different radii along the axes.
    std::vector<Vec3> c{Vec3::Zero()};
    std::vector<double> r{1.0};
    const double radii[6] = {0.5, 0.6, 0.7, 0.8, 0.9, 0.95};
    for (int k = 0; k < 6; ++k) {
        Vec3 d = Vec3::Zero();
        d[k % 3] = (k < 3 ? 1.5 : -1.5);
        c.push_back(d);
        r.push_back(radii[k]);
    }
    const auto f = sphere_features(make_sphere_set(c, r));
    ASSERT_EQ(f[0].present, 4);
    // Arms towards radii 0.95, 0.9, 0.8, 0.7 in that order.
    for (int k = 0; k < 4; ++k) {
        const double g = (radii[5 - k] - 1.0) / 1.5;
        EXPECT_NEAR(f[0].length[std::size_t(k)], 1.0 + g / std::sqrt(1 + g * g), 1e-12);
    }
}

TEST(FeatureDistance, EqualsTheSlowDefinitionAndIsSymmetric) {
    std::mt19937 rng(3);
    for (int trial = 0; trial < 3000; ++trial) {
        const SphereFeature a = random_feature(rng), b = random_feature(rng);
        const double d = feature_distance(a, b);
        EXPECT_NEAR(d, reference_distance(a, b), 1e-9) << "trial " << trial;
        EXPECT_NEAR(d, feature_distance(b, a), 1e-9);
        EXPECT_LE(feature_distance_bound(a, b), d + 1e-12);
        EXPECT_GE(d, 0.0);
        // The thresholded variant: exact below the threshold, at least it above.
        const double limit = d * std::uniform_real_distribution<double>(0.2, 2.0)(rng);
        const double below = feature_distance_below(a, b, limit);
        if (below < limit) EXPECT_NEAR(below, d, 1e-9);
        else EXPECT_GE(d, limit - 1e-12);
    }
}

TEST(FeatureDistance, RotatedFeatureIsAtDistanceZeroWithThatRotation) {
    std::mt19937 rng(8);
    for (int trial = 0; trial < 200; ++trial) {
        SphereFeature a = random_feature(rng);
        a.present = 3 + int(rng() % 2);  // enough arms to fix the rotation
        std::normal_distribution<double> g;
        for (int k = 0; k < kFeatureArms; ++k) {
            a.length[std::size_t(k)] = k < a.present ? 0.5 + 0.3 * k : missing_arm_length();
            a.arm[std::size_t(k)] = k < a.present ? Vec3(a.length[std::size_t(k)] * Vec3(g(rng), g(rng), g(rng)).normalized())
                                                  : Vec3::Zero();
        }
        const Eigen::Matrix3d q = random_rotation(rng);
        SphereFeature b = a;
        for (int k = 0; k < a.present; ++k) b.arm[std::size_t(k)] = q * a.arm[std::size_t(k)];
        std::swap(b.arm[0], b.arm[1]);  // order does not matter
        std::swap(b.length[0], b.length[1]);
        Eigen::Matrix3d r;
        EXPECT_NEAR(feature_distance(a, b, &r), 0.0, 1e-9);
        EXPECT_LT((r - q).norm(), 1e-6) << "trial " << trial;
    }
}

TEST(FeatureDistance, TiesGoToThePriorRotation) {
    // One arm each: any spin about the arm is optimal; the prior picks it.
    SphereFeature a, b;
    a.present = b.present = 1;
    a.arm[0] = Vec3(1, 0, 0);
    b.arm[0] = Vec3(1, 0, 0);
    a.length = b.length = {1.0, missing_arm_length(), missing_arm_length(), missing_arm_length()};
    const Eigen::Matrix3d spin = Eigen::AngleAxisd(0.7, Vec3::UnitX()).toRotationMatrix();
    Eigen::Matrix3d r;
    EXPECT_NEAR(feature_distance(a, b, &r, &spin), 0.0, 1e-12);
    EXPECT_LT((r - spin).norm(), 1e-6);
    EXPECT_NEAR(feature_distance(a, b, &r), 0.0, 1e-12);
    EXPECT_LT((r - Eigen::Matrix3d::Identity()).norm(), 1e-6);
}

TEST(SphereFeatures, RejectsBadSpheres) {
    EXPECT_THROW(sphere_features(make_sphere_set({Vec3(0, 0, 0)}, {-1.0})), Error);
}

namespace {

/// 400 spheres on the line through the origin along (1, 2, 3), their centres then moved by
/// @p offset (which rounds them off the line by about 1e-16) and radii between 0.1 and 0.3.
SphereSet collinear(const Vec3& offset, bool equal_radii) {
    std::mt19937 rng(4);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<double> t(400);
    for (double& x : t) x = 10 * u(rng);
    std::sort(t.begin(), t.end());
    std::vector<Vec3> c;
    std::vector<double> r;
    const Vec3 d = Vec3(1, 2, 3).normalized();
    for (const double x : t) {
        c.push_back(x * d + offset);
        r.push_back(equal_radii ? 0.2 : 0.1 + 0.2 * u(rng));
    }
    return make_sphere_set(c, r);
}

}  // namespace

TEST(SphereFeatures, NearlyCollinearCentresKeepOnlyTheirChainNeighbours) {
    // Issue 14: centres a rounding error off a line triangulate into slivers whose power
    // cells also meet far away; those neighbours (and so the features) depended on the
    // rounding, and a shifted copy matched itself at 0.2 instead of 0.
    const SphereSet exact = collinear(Vec3::Zero(), true), moved = collinear(Vec3(0.5, 0.3, -0.2), true);
    const auto all = power_neighbours(moved);
    std::size_t spurious = 0;
    for (std::size_t i = 0; i < all.size(); ++i) spurious += all[i].size() > 2;
    EXPECT_GT(spurious, 0u);  // the rounding's neighbours are there in the full diagram
    const auto local = local_power_neighbours(moved, kFeatureReach);
    for (std::uint32_t i = 0; i < local.size(); ++i) {
        std::vector<std::uint32_t> chain;
        if (i > 0) chain.push_back(i - 1);
        if (i + 1 < local.size()) chain.push_back(i + 1);
        EXPECT_EQ(local[i], chain) << "sphere " << i;
    }
    const auto fa = sphere_features(exact), fb = sphere_features(moved);
    for (std::size_t i = 0; i < fa.size(); ++i) {
        ASSERT_EQ(fa[i].present, fb[i].present) << i;
        EXPECT_LT(feature_distance(fa[i], fb[i]), 1e-12) << i;
    }
}

TEST(SphereFeatures, EqualRadiiTakeTheNearestNeighboursWhateverTheOrder) {
    // Ties in radius were broken by index: the features (and the distance of a set to its
    // own permutation) depended on the order of the input.
    std::mt19937 rng(2);
    std::uniform_real_distribution<double> u(0.0, 10.0);
    std::vector<Vec3> c;
    for (int i = 0; i < 300; ++i) c.emplace_back(u(rng), u(rng), u(rng));
    const SphereSet s = make_sphere_set(c, std::vector<double>(c.size(), 0.6));
    std::vector<std::size_t> perm(c.size());
    std::iota(perm.begin(), perm.end(), std::size_t(0));
    std::shuffle(perm.begin(), perm.end(), rng);
    std::vector<Vec3> pc;
    for (const std::size_t p : perm) pc.push_back(c[p]);
    const auto f = sphere_features(s), g = sphere_features(make_sphere_set(pc, std::vector<double>(c.size(), 0.6)));
    for (std::size_t k = 0; k < perm.size(); ++k) EXPECT_LT(feature_distance(f[perm[k]], g[k]), 1e-12) << k;
}
