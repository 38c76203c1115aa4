// Registration from matched spheres (thesis 6.4.1): known similarities of bunny00 and hand
// between separately converted models, and an affine map against a coarser resampling.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <random>

#include "test_support.h"
#include "uos/core/error.h"
#include "uos/match/registration.h"
#include "uos/simplify/simplify.h"

using namespace uos;
using namespace uos::test;

namespace {

struct Case {
    const char* mesh;
    unsigned seed;
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.mesh << " seed " << c.seed; }

class SimilarityRecovery : public ::testing::TestWithParam<Case> {};

}  // namespace

TEST_P(SimilarityRecovery, WithinTwoDegreesOnePercentAndTwoPercent) {
    const TriangleMesh mesh = read_mesh(cgal_mesh(GetParam().mesh));
    Vec3 lo, hi;
    mesh_bounds(mesh, lo, hi);
    const double diagonal = (hi - lo).norm();
    std::mt19937 rng(GetParam().seed);
    std::normal_distribution<double> g;
    const Eigen::Matrix3d r = Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized().toRotationMatrix();
    const double s = std::uniform_real_distribution<double>(0.5, 2.0)(rng);
    const Vec3 t = Vec3(g(rng), g(rng), g(rng)) * diagonal;
    // Both models converted and fitted on their own grids: different spheres.
    const SphereSet a = fitted_spheres(mesh, 96, 256);
    const SphereSet b = fitted_spheres(transformed_mesh(mesh, s * r, t), 96, 256);
    const Registration reg = register_spheres(a, b);
    const Eigen::Matrix3d l = reg.transform.topLeftCorner<3, 3>();
    const double scale = std::cbrt(l.determinant());
    const Eigen::Matrix3d rot = l / scale;
    const double degrees = Eigen::AngleAxisd(rot.transpose() * r).angle() * 180.0 / M_PI;
    const Vec3 centre = 0.5 * (lo + hi);
    const double shift = ((l * centre + reg.transform.topRightCorner<3, 1>()) - (s * r * centre + t)).norm() / (s * diagonal);
    EXPECT_LT(degrees, 2.0);
    EXPECT_LT(shift, 0.01);
    EXPECT_LT(std::abs(scale / s - 1.0), 0.02);
    EXPECT_GE(reg.iterations, 1);
    std::printf("    %s: rotation %.3f deg, translation %.3f%% of the diagonal, scale %.3f%%, %d fits\n",
                GetParam().mesh, degrees, 100 * shift, 100 * std::abs(scale / s - 1.0), reg.iterations);
}

INSTANTIATE_TEST_SUITE_P(BunnyAndHand, SimilarityRecovery,
                         ::testing::Values(Case{"bunny00.off", 7}, Case{"bunny00.off", 8}, Case{"hand.off", 7},
                                           Case{"hand.off", 8}));

TEST(Registration, AffineAgainstACoarserResamplingLikeThePetBrain) {
    // Thesis 6.4.1's 3D example: a model against a transformed copy resampled at a coarser
    // voxel size (here 3x), both simplified; the model is scaled to a unit diagonal so that
    // translation entries compare with the same 0.05 as the others.
    TriangleMesh mesh = read_mesh(cgal_mesh("bunny00.off"));
    Vec3 lo, hi;
    mesh_bounds(mesh, lo, hi);
    mesh = transformed_mesh(mesh, Eigen::Matrix3d::Identity() / (hi - lo).norm(), -0.5 * (lo + hi) / (hi - lo).norm());
    // The thesis's matrix (its translation given in voxels of the 64^3 volume).
    Eigen::Matrix4d truth;
    truth << 0.9659, -0.2588, 0.0000, -5.0 / 64, 0.2578, 0.9623, 0.0872, 5.6 / 64, -0.0226, -0.0842, 0.9962, 0.2 / 64,
        0, 0, 0, 1;
    SimplifyOptions so;
    so.mode = SimplifyMode::Tolerance;
    so.value = 1.0 / 64;
    ConvertOptions fine, coarse;
    fine.resolution = 96;
    coarse.resolution = 32;
    const SphereSet a = simplify_spheres(convert_mesh(mesh, fine).spheres, so).spheres;
    const SphereSet b = simplify_spheres(
        convert_mesh(transformed_mesh(mesh, truth.topLeftCorner<3, 3>(), truth.topRightCorner<3, 1>()), coarse).spheres, so).spheres;
    RegistrationOptions o;
    o.kind = TransformKind::Affine;
    const Registration reg = register_spheres(a, b, o);
    const double worst = (reg.transform - truth).topRows<3>().cwiseAbs().maxCoeff();
    EXPECT_LT(worst, 0.05) << reg.transform;
    std::printf("    affine: %zu and %zu spheres, worst matrix entry off by %.4f after %d fits\n", a.size(), b.size(),
                worst, reg.iterations);
}

TEST(Registration, ExactCopyIsRecoveredExactly) {
    const SphereSet a = fitted_spheres(hand_mesh(), 48, 120);
    Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
    t.topLeftCorner<3, 3>() = 0.8 * Eigen::AngleAxisd(1.0, Vec3(1, 2, 3).normalized()).toRotationMatrix();
    t.topRightCorner<3, 1>() = Vec3(1, 2, 3);
    for (const TransformKind kind : {TransformKind::Similarity, TransformKind::Affine}) {
        RegistrationOptions o;
        o.kind = kind;
        const Registration reg = register_spheres(a, transform_spheres(a, t), o);
        EXPECT_LT((reg.transform - t).norm(), 1e-6);
        EXPECT_TRUE(reg.converged);
        EXPECT_LT(reg.rms, 1e-6);
    }
}

TEST(Registration, RejectsBadOptions) {
    const SphereSet a = make_sphere_set({Vec3(0, 0, 0), Vec3(1, 0, 0)}, {0.6, 0.6});
    RegistrationOptions o;
    o.trim = 0.0;
    EXPECT_THROW(register_spheres(a, a, o), Error);
    o.trim = 0.5;
    o.max_iterations = -1;
    EXPECT_THROW(register_spheres(a, a, o), Error);
}

TEST(Registration, CollinearSetOntoItsShiftedCopy) {
    const SphereSet a = test::collinear_spheres(300, 6);
    Eigen::Matrix4d shift = Eigen::Matrix4d::Identity();
    shift.topRightCorner<3, 1>() = Vec3(0.5, 0.3, -0.2);
    const SphereSet b = transform_spheres(a, shift);
    const Registration reg = register_spheres(a, b);
    // The turn about the line is free; every centre must land on its copy.
    const SphereSet moved = transform_spheres(a, reg.transform);
    EXPECT_LT((moved.centers - b.centers).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT(reg.rms, 1e-9);
    EXPECT_NEAR(transform_scale(reg.transform), 1.0, 1e-9);
    EXPECT_LT(reg.match.shape_distance, 1e-12);
}

TEST(Registration, IdenticalSpheresRegisterByTheirOffset) {
    // All spheres at one point: the fit had "no 2 distinct points"; it is a translation
    // (any turn about the point fits as well).
    const std::size_t n = 200;
    const SphereSet a = make_sphere_set(std::vector<Vec3>(n, Vec3(1, 2, 3)), std::vector<double>(n, 0.5));
    const SphereSet b = make_sphere_set(std::vector<Vec3>(n, Vec3(1.5, 2.3, 2.8)), std::vector<double>(n, 0.5));
    for (const TransformKind kind : {TransformKind::Rigid, TransformKind::Similarity}) {
        RegistrationOptions o;
        o.kind = kind;
        const Registration reg = register_spheres(a, b, o);
        const SphereSet moved = transform_spheres(a, reg.transform);
        EXPECT_LT((moved.centers - b.centers).cwiseAbs().maxCoeff(), 1e-9);
        EXPECT_NEAR(moved.radii[0], 0.5, 1e-9);
    }
    RegistrationOptions affine;
    affine.kind = TransformKind::Affine;
    EXPECT_THROW(register_spheres(a, b, affine), Error);
}
