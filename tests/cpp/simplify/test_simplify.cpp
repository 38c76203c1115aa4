// simplify_spheres (thesis ch. 4): the simplified union contains the input's, reaches at
// most its error bound beyond it, and the sphericity / tolerance / count modes do what
// they promise, on the dense spheres of CGAL's hand.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <random>
#include <set>
#include <tuple>

#include "test_support.h"
#include "uos/convert/convert.h"
#include "uos/core/error.h"
#include "uos/simplify/simplify.h"
#include "uos/measure/surface_distance.h"
#include "uos/surface/union_surface.h"

namespace uos {
namespace {

using test::dense_hand;
using test::hand_diagonal;
using test::hand_mesh;


/// @p s with every radius grown by @p t: "inside grown(s, t)" = "within t of the union of s".
SphereSet grown(const SphereSet& s, double t) {
    SphereSet g = s;
    g.radii.array() += t;
    return g;
}

/// Points well inside the spheres of @p s: each centre and the points at 0.99 r along the
/// six axis directions.
std::vector<Vec3> points_inside(const SphereSet& s) {
    std::vector<Vec3> out;
    out.reserve(7 * s.size());
    for (std::size_t i = 0; i < s.size(); ++i) {
        const Vec3 c = s.centers.row(Eigen::Index(i)).transpose();
        const double r = 0.99 * s.radii[Eigen::Index(i)];
        out.push_back(c);
        for (int a = 0; a < 3; ++a) {
            Vec3 e = Vec3::Zero();
            e[a] = r;
            out.push_back(c + e);
            out.push_back(c - e);
        }
    }
    return out;
}

/// The number of @p points not strictly inside the union of @p spheres (reports the first few).
std::size_t count_outside(const SphereSet& spheres, const std::vector<Vec3>& points, const char* what) {
    const UnionIndex index(spheres);
    std::size_t bad = 0;
    for (const auto& p : points)
        if (!index.inside(p) && ++bad <= 3) ADD_FAILURE() << what << ": point " << p.transpose() << " is not inside";
    return bad;
}

/// The number of union-surface samples of @p outer farther than @p reach from the union of
/// @p inner (exact per sample: a sample is within reach when it lies in a grown sphere).
std::size_t count_beyond(const SphereSet& outer, const SphereSet& inner, double reach, double spacing,
                         const char* what) {
    const auto samples = sample_union_surface(outer, spacing);
    EXPECT_GT(samples.size(), 100u) << what << ": too few union samples for the check to mean anything";
    const SphereSet g = grown(inner, reach);
    const UnionIndex index(g);
    std::size_t bad = 0;
    for (const auto& q : samples)
        if (!index.inside(q) && ++bad <= 3)
            ADD_FAILURE() << what << ": union surface point " << q.transpose() << " is over " << reach
                          << " from the input union";
    return bad;
}

SimplifyResult simplify(const SphereSet& s, SimplifyMode mode, double value, bool remove_redundant = true) {
    SimplifyOptions o;
    o.mode = mode;
    o.value = value;
    o.remove_redundant = remove_redundant;
    return simplify_spheres(s, o);
}

TEST(SimplifySpheres, SigmaModeContainsTheInputAndReachesAtMostTheBound) {
    const auto& dense = dense_hand();
    ASSERT_GT(dense.size(), 2000u);
    const auto inside = points_inside(dense);
    const double rmax = dense.radii.maxCoeff();
    const double spacing = hand_diagonal() / 300.0;
    for (double sigma : {0.97, 0.9}) {
        SCOPED_TRACE("sigma " + std::to_string(sigma));
        const auto r = simplify(dense, SimplifyMode::Sphericity, sigma);
        ASSERT_GT(r.spheres.size(), 0u);
        ASSERT_LT(r.spheres.size(), dense.size());
        EXPECT_EQ(r.cluster.size(), dense.size());
        EXPECT_NEAR(r.error_bound, 2 * rmax * (1 - sigma) / sigma, 1e-12 * rmax);
        EXPECT_EQ(count_outside(r.spheres, inside, "containment"), 0u);
        // Observation 3: no output surface point lies farther than error_bound from the input.
        EXPECT_EQ(count_beyond(r.spheres, dense, r.error_bound * (1 + 1e-9) + 1e-12 * rmax, spacing, "reach"), 0u);
    }
}

TEST(SimplifySpheres, SigmaModeCountNeverIncreasesAsSigmaDecreases) {
    const auto& dense = dense_hand();
    std::size_t previous = std::numeric_limits<std::size_t>::max();
    for (double sigma : {1.0, 0.99, 0.97, 0.95, 0.9, 0.8, 0.6}) {
        const auto n = simplify(dense, SimplifyMode::Sphericity, sigma).spheres.size();
        EXPECT_LE(n, previous) << "sigma " << sigma;
        previous = n;
    }
    EXPECT_LT(previous, dense.size() / 10);  // the sweep really simplifies
}

TEST(SimplifySpheres, RedundantRemovalKeepsTheUnion) {
    const auto& dense = dense_hand();
    const auto full = simplify(dense, SimplifyMode::Sphericity, 0.95, false);
    const auto reduced = simplify(dense, SimplifyMode::Sphericity, 0.95, true);
    EXPECT_EQ(full.redundant_removed, 0u);
    EXPECT_EQ(full.cluster_count, full.spheres.size());
    EXPECT_EQ(reduced.cluster_count, full.spheres.size());
    EXPECT_EQ(reduced.redundant_removed, reduced.cluster_count - reduced.spheres.size());
    EXPECT_GT(reduced.redundant_removed, 0u) << "the check below would be vacuous";
    EXPECT_EQ(reduced.cluster, full.cluster);
    EXPECT_EQ(reduced.sigma, full.sigma);
    EXPECT_EQ(reduced.error_bound, full.error_bound);

    // The reduced set is a subset of the clusters...
    std::set<std::tuple<double, double, double, double>> all;
    for (std::size_t i = 0; i < full.spheres.size(); ++i) {
        const auto c = full.spheres.centers.row(Eigen::Index(i));
        all.insert({c(0), c(1), c(2), full.spheres.radii[Eigen::Index(i)]});
    }
    for (std::size_t i = 0; i < reduced.spheres.size(); ++i) {
        const auto c = reduced.spheres.centers.row(Eigen::Index(i));
        ASSERT_TRUE(all.count({c(0), c(1), c(2), reduced.spheres.radii[Eigen::Index(i)]})) << "sphere " << i;
    }
    // ... whose union holds every point of the clusters' union: the fixed points of every
    // cluster sphere, and random points inside them.
    auto pts = points_inside(full.spheres);
    std::mt19937 rng(2024);
    std::normal_distribution<double> g(0.0, 1.0);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (std::size_t i = 0; i < full.spheres.size(); ++i)
        for (int k = 0; k < 20; ++k) {
            Vec3 d(g(rng), g(rng), g(rng));
            d.normalize();
            const double t = 0.999 * std::cbrt(u(rng)) * full.spheres.radii[Eigen::Index(i)];
            pts.push_back(full.spheres.centers.row(Eigen::Index(i)).transpose() + t * d);
        }
    EXPECT_EQ(count_outside(reduced.spheres, pts, "after redundant removal"), 0u);
    EXPECT_EQ(count_outside(reduced.spheres, points_inside(dense), "input after redundant removal"), 0u);
}

TEST(SimplifySpheres, ToleranceModeStaysWithinTheTolerance) {
    // A coarser dense set (resolution 32) keeps the measurement of the dense union cheap:
    // sampling a union's surface costs its spheres' total area, and dense spheres overlap deeply.
    const auto& mesh = hand_mesh();
    const SphereSet dense = [&] {
        ConvertOptions o;
        o.resolution = 32;
        return convert_mesh(mesh, o).spheres;
    }();
    const double diag = hand_diagonal();
    const double eps = 0.01 * diag;
    const auto r = simplify(dense, SimplifyMode::Tolerance, eps);
    ASSERT_LT(r.spheres.size(), dense.size() / 2);
    EXPECT_EQ(r.error_bound, eps);
    EXPECT_EQ(count_outside(r.spheres, points_inside(dense), "containment"), 0u);

    // Every point of the simplified union's surface lies within eps of the dense union
    // (exact per sample; the samples are at spacing diag / 400).
    EXPECT_EQ(count_beyond(r.spheres, dense, eps + 1e-9 * diag, diag / 400.0, "tolerance"), 0u);

    // Against the mesh: each measurement lies within its sampling spacing (a_s for the
    // simplified union, a_d for the dense one) of the true value, so
    // measured H(simplified) <= measured H(dense) + eps + a_s + a_d.
    const double a_s = diag / 300.0, a_d = diag / 80.0;
    const auto ds = union_mesh_distance(r.spheres, mesh, a_s);
    const auto dd = union_mesh_distance(dense, mesh, a_d);
    std::cout << "tolerance " << eps / diag << " of the diagonal: " << dense.size() << " -> " << r.spheres.size()
              << " spheres, Hausdorff " << dd.hausdorff / diag << " -> " << ds.hausdorff / diag << "\n";
    EXPECT_LE(ds.union_to_mesh, dd.union_to_mesh + eps + a_s + a_d);
    EXPECT_LE(ds.hausdorff, dd.hausdorff + eps + a_s + a_d);
}

TEST(SimplifySpheres, CountModeHitsTheTarget) {
    const auto& dense = dense_hand();
    const auto inside = points_inside(dense);
    const double spacing = hand_diagonal() / 300.0;
    const std::size_t at_one = simplify(dense, SimplifyMode::Sphericity, 1.0).spheres.size();
    ASSERT_GT(at_one, 1500u);
    for (std::size_t n : {1500, 300, 64, 10}) {
        SCOPED_TRACE("target " + std::to_string(n));
        const auto r = simplify(dense, SimplifyMode::Count, double(n));
        const double gap = std::abs(double(r.spheres.size()) - double(n));
        EXPECT_LE(gap, 0.01 * double(n)) << "got " << r.spheres.size();
        EXPECT_EQ(count_outside(r.spheres, inside, "containment"), 0u);
        EXPECT_EQ(count_beyond(r.spheres, dense, r.error_bound * (1 + 1e-9) + 1e-12 * dense.radii.maxCoeff(),
                               spacing, "reach"),
                  0u)
            << "error bound " << r.error_bound;
    }
}

TEST(SimplifySpheres, CountModeRejectsUnreachableCounts) {
    const auto& dense = dense_hand();
    const std::size_t at_one = simplify(dense, SimplifyMode::Sphericity, 1.0).spheres.size();
    EXPECT_THROW(simplify(dense, SimplifyMode::Count, double(at_one + 1)), Error);
    EXPECT_THROW(simplify(dense, SimplifyMode::Count, 0.0), Error);
    EXPECT_THROW(simplify(dense, SimplifyMode::Count, -5.0), Error);
    EXPECT_THROW(simplify(dense, SimplifyMode::Count, 10.5), Error);
    EXPECT_THROW(simplify(dense, SimplifyMode::Count, std::nan("")), Error);
    // Exactly what sigma = 1 keeps is reachable.
    EXPECT_EQ(simplify(dense, SimplifyMode::Count, double(at_one)).spheres.size(), at_one);
}

TEST(SimplifySpheres, BadInputIsAnError) {
    const auto s = make_sphere_set({Vec3(0, 0, 0), Vec3(3, 0, 0), Vec3(0.1, 0, 0)}, {1.0, 1.0, 0.5});
    for (double sigma : {0.0, -0.5, 1.0001, 1.5, std::nan(""), std::numeric_limits<double>::infinity()})
        EXPECT_THROW(simplify(s, SimplifyMode::Sphericity, sigma), Error) << "sigma " << sigma;
    for (double eps : {-1e-9, -1.0, std::nan(""), std::numeric_limits<double>::infinity()})
        EXPECT_THROW(simplify(s, SimplifyMode::Tolerance, eps), Error) << "tolerance " << eps;
    for (auto mode : {SimplifyMode::Sphericity, SimplifyMode::Tolerance, SimplifyMode::Count}) {
        const double value = mode == SimplifyMode::Sphericity ? 0.9 : mode == SimplifyMode::Tolerance ? 0.1 : 1.0;
        auto nan_radius = s;
        nan_radius.radii[1] = std::nan("");
        EXPECT_THROW(simplify(nan_radius, mode, value), Error);
        auto zero_radius = s;
        zero_radius.radii[1] = 0.0;
        EXPECT_THROW(simplify(zero_radius, mode, value), Error);
        auto nan_centre = s;
        nan_centre.centers(2, 1) = std::nan("");
        EXPECT_THROW(simplify(nan_centre, mode, value), Error);
    }
    // The valid set itself simplifies.
    EXPECT_EQ(simplify(s, SimplifyMode::Sphericity, 1.0).spheres.size(), 2u);
}

TEST(SimplifySpheres, IdenticalSpheresSimplifyToThatSphereInEveryMode) {
    const std::size_t n = 100000;
    const SphereSet s = make_sphere_set(std::vector<Vec3>(n, Vec3(-3, 0.5, 7)), std::vector<double>(n, 0.25));
    std::vector<SimplifyOptions> modes(5);
    modes[1].mode = SimplifyMode::Tolerance;
    modes[1].value = 0.01;
    modes[2].mode = SimplifyMode::Count;
    modes[2].value = 1;
    modes[3].value = 1.0;
    modes[4].remove_redundant = false;
    for (const SimplifyOptions& o : modes) {
        const SimplifyResult r = simplify_spheres(s, o);
        ASSERT_EQ(r.spheres.size(), 1u);
        EXPECT_EQ(r.spheres.centers.row(0), s.centers.row(0));
        EXPECT_EQ(r.spheres.radii[0], 0.25);
        EXPECT_EQ(r.cluster.size(), n);
    }
    SimplifyOptions two;
    two.mode = SimplifyMode::Count;
    two.value = 2;
    EXPECT_THROW(simplify_spheres(s, two), Error);  // more than the set reduces to
}

}  // namespace
}  // namespace uos
