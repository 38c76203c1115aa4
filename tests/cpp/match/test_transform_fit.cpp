// Least-squares transforms from matched points.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <random>

#include "uos/core/error.h"
#include "uos/match/internal/transform_fit.h"

using namespace uos;

namespace {

PointArray random_points(std::mt19937& rng, int n) {
    std::normal_distribution<double> g;
    PointArray p(n, 3);
    for (int i = 0; i < n; ++i) p.row(i) = Eigen::RowVector3d(g(rng), 2 * g(rng), 0.5 * g(rng));
    return p;
}

PointArray apply(const Eigen::Matrix4d& t, const PointArray& p) {
    return (p * t.topLeftCorner<3, 3>().transpose()).rowwise() + t.topRightCorner<3, 1>().transpose();
}

Eigen::Matrix4d similarity(std::mt19937& rng, double scale) {
    std::normal_distribution<double> g;
    Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
    t.topLeftCorner<3, 3>() = scale * Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized().toRotationMatrix();
    t.topRightCorner<3, 1>() = Vec3(g(rng), g(rng), g(rng)) * 5;
    return t;
}

}  // namespace

TEST(TransformFit, RecoversExactRigidSimilarityAndAffineMaps) {
    std::mt19937 rng(2);
    for (int trial = 0; trial < 50; ++trial) {
        const PointArray src = random_points(rng, 30);
        const Eigen::VectorXd w = Eigen::VectorXd::Ones(30);
        const Eigen::Matrix4d rigid = similarity(rng, 1.0);
        EXPECT_LT((fit_transform(src, apply(rigid, src), w, TransformKind::Rigid) - rigid).norm(), 1e-9);
        const Eigen::Matrix4d sim = similarity(rng, 0.3 + 2 * trial / 50.0);
        const Eigen::VectorXd rs = Eigen::VectorXd::Constant(30, 0.2);
        const Eigen::VectorXd rd = rs * transform_scale(sim);
        EXPECT_LT((fit_transform(src, apply(sim, src), w, TransformKind::Similarity) - sim).norm(), 1e-9);
        EXPECT_LT((fit_transform(src, apply(sim, src), w, TransformKind::Similarity, &rs, &rd) - sim).norm(), 1e-9);
        Eigen::Matrix4d aff = sim;
        aff(0, 1) += 0.3;
        aff(2, 0) -= 0.2;
        EXPECT_LT((fit_transform(src, apply(aff, src), w, TransformKind::Affine) - aff).norm(), 1e-9);
    }
}

TEST(TransformFit, WeightsSelectThePointsThatCount) {
    std::mt19937 rng(4);
    const PointArray src = random_points(rng, 20);
    const Eigen::Matrix4d t = similarity(rng, 1.0);
    PointArray dst = apply(t, src);
    dst.row(0) += Eigen::RowVector3d(100, -50, 20);  // an outlier with weight 0
    Eigen::VectorXd w = Eigen::VectorXd::Ones(20);
    w[0] = 0.0;
    EXPECT_LT((fit_transform(src, dst, w, TransformKind::Rigid) - t).norm(), 1e-9);
    EXPECT_GT((fit_transform(src, dst, Eigen::VectorXd::Ones(20), TransformKind::Rigid) - t).norm(), 1e-3);
}

TEST(TransformFit, NeverReturnsAReflection) {
    std::mt19937 rng(6);
    const PointArray src = random_points(rng, 12);
    PointArray mirrored = src;
    mirrored.col(0) *= -1.0;
    const Eigen::Matrix4d t = fit_transform(src, mirrored, Eigen::VectorXd::Ones(12), TransformKind::Rigid);
    EXPECT_NEAR((t.topLeftCorner<3, 3>().determinant()), 1.0, 1e-9);
}

TEST(TransformFit, TransformSpheresScalesRadiiByTheCubeRootOfTheDeterminant) {
    std::mt19937 rng(1);
    const Eigen::Matrix4d t = similarity(rng, 2.5);
    const SphereSet s = make_sphere_set({Vec3(1, 2, 3), Vec3(-1, 0, 0)}, {0.5, 1.0});
    const SphereSet m = transform_spheres(s, t);
    EXPECT_NEAR(transform_scale(t), 2.5, 1e-12);
    EXPECT_NEAR(m.radii[1], 2.5, 1e-12);
    EXPECT_LT((m.centers.row(0).transpose() - (t.topLeftCorner<3, 3>() * Vec3(1, 2, 3) + t.topRightCorner<3, 1>())).norm(), 1e-12);
}

TEST(TransformFit, RejectsWhatCannotFixTheClass) {
    PointArray flat(5, 3);
    flat << 0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0, 2, 1, 0;  // one plane
    const Eigen::VectorXd w = Eigen::VectorXd::Ones(5);
    EXPECT_THROW(fit_transform(flat, flat, w, TransformKind::Affine), Error);
    EXPECT_NO_THROW(fit_transform(flat, flat, w, TransformKind::Rigid));
    EXPECT_THROW(fit_transform(flat, flat.topRows(4), w, TransformKind::Rigid), Error);
    EXPECT_THROW(fit_transform(flat, flat, Eigen::VectorXd::Zero(5), TransformKind::Rigid), Error);
    EXPECT_THROW(fit_transform(flat, flat, -w, TransformKind::Rigid), Error);
}

TEST(TransformFit, CollinearPointsKeepThePriorsTurnAboutTheirLine) {
    // Collinear points fix the rotation up to a turn about their line: the fit takes the
    // rotation closest to the prior, not one that rounding picks (registration of a
    // collinear set wandered about the line from round to round).
    const Vec3 d = Vec3(1, 2, 3).normalized();
    PointArray src(50, 3);
    for (int i = 0; i < 50; ++i) src.row(i) = (0.1 * i * d).transpose();
    const Eigen::Matrix3d turn = Eigen::AngleAxisd(0.7, d).toRotationMatrix();
    const Eigen::Matrix3d tilt = Eigen::AngleAxisd(0.4, Vec3(1, 0, 0)).toRotationMatrix();
    Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
    t.topLeftCorner<3, 3>() = tilt;
    t.topRightCorner<3, 1>() = Vec3(0.5, 0.3, -0.2);
    const PointArray dst = apply(t, src);
    const Eigen::VectorXd w = Eigen::VectorXd::Ones(50);
    for (const TransformKind kind : {TransformKind::Rigid, TransformKind::Similarity}) {
        const Eigen::Matrix3d prior = tilt * turn;  // maps the line as the truth does
        const Eigen::Matrix4d fit = fit_transform(src, dst, w, kind, nullptr, nullptr, &prior);
        EXPECT_LT((apply(fit, src) - dst).norm(), 1e-9);
        EXPECT_LT((fit.topLeftCorner<3, 3>() - prior).norm(), 1e-6);
        const Eigen::Matrix4d plain = fit_transform(src, dst, w, kind);  // prior: the identity
        EXPECT_LT((apply(plain, src) - dst).norm(), 1e-9);
    }
}

TEST(TransformFit, CoincidentPointsGiveATranslation) {
    PointArray src(5, 3), dst(5, 3);
    for (int i = 0; i < 5; ++i) {
        src.row(i) = Eigen::RowVector3d(1, 2, 3);
        dst.row(i) = Eigen::RowVector3d(1.5, 2.3, 2.8);
    }
    const Eigen::VectorXd w = Eigen::VectorXd::Ones(5);
    const Eigen::Matrix4d rigid = fit_transform(src, dst, w, TransformKind::Rigid);
    EXPECT_LT((rigid.topLeftCorner<3, 3>() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
    EXPECT_LT((apply(rigid, src) - dst).norm(), 1e-12);
    const Eigen::VectorXd rs = Eigen::VectorXd::Constant(5, 0.5), rd = Eigen::VectorXd::Constant(5, 1.0);
    const Eigen::Matrix4d sim = fit_transform(src, dst, w, TransformKind::Similarity, &rs, &rd);
    EXPECT_NEAR(transform_scale(sim), 2.0, 1e-12);  // from the radii
    EXPECT_LT((apply(sim, src) - dst).norm(), 1e-12);
    EXPECT_THROW(fit_transform(src, apply(Eigen::Matrix4d::Identity(), PointArray::Random(5, 3)), w,
                               TransformKind::Similarity),
                 Error);  // no spread and no radii: no scale
    EXPECT_THROW(fit_transform(src, dst, w, TransformKind::Affine), Error);
}
