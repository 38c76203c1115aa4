// fit_spheres (budget fit): exactly count spheres, a small two-sided Hausdorff distance
// that falls with the budget, a good volume overlap, a conservative fit that contains the
// mesh's solid, a measured distance that agrees with an independent measurement, and
// errors for bad input; on CGAL's hand.
#include <gtest/gtest.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <map>
#include <random>
#include <tuple>

#include "test_support.h"
#include "uos/convert/convert.h"
#include "uos/core/error.h"
#include "uos/convert/fit_spheres.h"
#include "uos/measure/surface_distance.h"
#include "uos/surface/union_surface.h"
#include "uos/measure/volume_overlap.h"

namespace uos {
namespace {

using test::dense_hand;
using test::hand_diagonal;
using test::hand_mesh;


/// The fits are shared between tests (each is computed once).
const FitResult& hand_fit(std::size_t count, bool conservative, std::size_t surface_samples = 0) {
    static std::map<std::tuple<std::size_t, bool, std::size_t>, FitResult> cache;
    const auto key = std::make_tuple(count, conservative, surface_samples);
    auto it = cache.find(key);
    if (it == cache.end()) {
        FitOptions o;
        o.count = count;
        o.conservative = conservative;
        o.surface_samples = surface_samples;
        it = cache.emplace(key, fit_spheres(hand_mesh(), dense_hand(), o)).first;
    }
    return it->second;
}

SphereSet grown(const SphereSet& s, double t) {
    SphereSet g = s;
    g.radii.array() += t;
    return g;
}

/// Generalised winding number of the closed @p mesh at @p p (Van Oosterom-Strackee solid
/// angles): about 1 inside, 0 outside. Independent of the library's side tests.
double winding_number(const TriangleMesh& mesh, const Vec3& p) {
    double sum = 0;
    for (const auto& t : mesh.triangles) {
        const Vec3 a = mesh.vertices[t[0]] - p, b = mesh.vertices[t[1]] - p, c = mesh.vertices[t[2]] - p;
        const double la = a.norm(), lb = b.norm(), lc = c.norm();
        const double num = a.dot(b.cross(c));
        const double den = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
        sum += 2 * std::atan2(num, den);
    }
    return sum / (4 * M_PI);
}

/// Random area-weighted samples of the mesh surface (own generator and seed).
std::vector<Vec3> surface_samples(const TriangleMesh& mesh, std::size_t count, unsigned seed) {
    std::vector<double> cdf;
    double total = 0;
    for (const auto& f : mesh.triangles) {
        const Vec3 &a = mesh.vertices[f[0]], &b = mesh.vertices[f[1]], &c = mesh.vertices[f[2]];
        total += 0.5 * (b - a).cross(c - a).norm();
        cdf.push_back(total);
    }
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<Vec3> out;
    for (std::size_t k = 0; k < count; ++k) {
        const auto t = std::min<std::size_t>(
            std::size_t(std::lower_bound(cdf.begin(), cdf.end(), u(rng) * total) - cdf.begin()), cdf.size() - 1);
        const auto& f = mesh.triangles[t];
        const double s = std::sqrt(u(rng)), w = u(rng);
        out.push_back((1 - s) * mesh.vertices[f[0]] + s * (1 - w) * mesh.vertices[f[1]] + s * w * mesh.vertices[f[2]]);
    }
    return out;
}

TEST(FitSpheres, ReturnsExactlyTheCount) {
    for (std::size_t n : {16, 48}) {
        const auto& fit = hand_fit(n, false);
        EXPECT_EQ(fit.spheres.size(), n);
        EXPECT_EQ(fit.spheres.centers.rows(), Eigen::Index(n));
        for (std::size_t i = 0; i < fit.spheres.size(); ++i) {
            EXPECT_TRUE(fit.spheres.centers.row(Eigen::Index(i)).allFinite());
            EXPECT_GT(fit.spheres.radii[Eigen::Index(i)], 0.0);
        }
    }
    EXPECT_EQ(hand_fit(48, true).spheres.size(), 48u);
}

TEST(FitSpheres, HausdorffIsSmallAndFallsWithTheBudget) {
    const double diag = hand_diagonal();
    const auto& f16 = hand_fit(16, false);
    const auto& f48 = hand_fit(48, false);
    const double h16 = f16.distance.hausdorff / diag, h48 = f48.distance.hausdorff / diag;
    std::cout << "hand fit Hausdorff / diagonal: 16 spheres " << h16 << ", 48 spheres " << h48
              << "; mean at 48 " << f48.distance.mean / diag << "\n";
    EXPECT_LE(h48, 1.1 * h16);
    EXPECT_LT(h48, 0.035);  // the product's target for 48 spheres on the hand
    EXPECT_LT(f48.distance.mean, f48.distance.hausdorff);
    const auto overlap = union_mesh_overlap(f48.spheres, hand_mesh());
    std::cout << "hand fit IoU at 48: " << overlap.iou << " (accuracy " << overlap.accuracy << ")\n";
    EXPECT_GE(overlap.iou, 0.90);
}

TEST(FitSpheres, MeasuredDistanceAgreesWithAnIndependentMeasurement) {
    const double diag = hand_diagonal();
    for (std::size_t n : {16, 48}) {
        const auto& fit = hand_fit(n, false);
        const auto& d = fit.distance;
        EXPECT_NEAR(d.accuracy, diag / 500.0, 1e-12 * diag);
        EXPECT_GT(d.union_samples, 1000u);
        EXPECT_GT(d.mesh_samples, 1000u);
        EXPECT_EQ(d.hausdorff, std::max(d.union_to_mesh, d.mesh_to_union));
        // The same measurement repeated...
        const auto same = union_mesh_distance(fit.spheres, hand_mesh(), diag / 500.0);
        EXPECT_NEAR(same.hausdorff, d.hausdorff, 1e-9 * diag);
        EXPECT_NEAR(same.mean, d.mean, 1e-9 * diag);
        // ... and at another spacing: both are within their accuracy of the true values.
        const auto other = union_mesh_distance(fit.spheres, hand_mesh(), diag / 350.0);
        const double slack = d.accuracy + other.accuracy;
        EXPECT_NEAR(other.hausdorff, d.hausdorff, slack);
        EXPECT_NEAR(other.union_to_mesh, d.union_to_mesh, slack);
        EXPECT_NEAR(other.mesh_to_union, d.mesh_to_union, slack);
        EXPECT_NEAR(other.mean, d.mean, slack);
    }
}

/// What fit_spheres.h promises of a conservative fit: its union holds the surface samples
/// plus the sample spacing, and through them the mesh's solid. Checked with independent
/// points: 400k random surface samples of our own (the fit uses about 23k by default),
/// the mesh vertices, and interior points (by the winding number).
void expect_contains_the_solid(const FitResult& fit) {
    const auto& mesh = hand_mesh();
    const double diag = hand_diagonal();
    ASSERT_GT(fit.sample_spacing, 0.0);
    const double tiny = 1e-9 * diag;
    const SphereSet tol = grown(fit.spheres, tiny);
    const UnionIndex with_tiny(tol);

    // Surface.
    const auto surface = surface_samples(mesh, 400000, 987654321u);
    std::size_t surface_out = 0;
    double worst = 0;  // how far the worst outside sample lies outside the union
    for (const auto& p : surface)
        if (!with_tiny.inside(p)) {
            ++surface_out;
            double d = std::numeric_limits<double>::infinity();
            for (std::size_t j = 0; j < fit.spheres.size(); ++j)
                d = std::min(d, (p - fit.spheres.centers.row(Eigen::Index(j)).transpose()).norm() -
                                    fit.spheres.radii[Eigen::Index(j)]);
            worst = std::max(worst, d);
        }
    EXPECT_EQ(surface_out, 0u) << surface_out << " of " << surface.size()
                               << " surface samples lie outside the conservative union, the worst by " << worst
                               << " (" << worst / fit.sample_spacing << " sample spacings, " << worst / diag
                               << " of the diagonal)";

    // The mesh vertices.
    std::size_t vertices_out = 0;
    for (const auto& v : mesh.vertices) vertices_out += !with_tiny.inside(v);
    EXPECT_EQ(vertices_out, 0u) << "mesh vertices outside the conservative union";

    // Interior: the dense spheres' centres and random points inside them, and random points
    // of the bounding box, each kept when the winding number puts it inside the mesh.
    const auto& dense = dense_hand();
    std::vector<Vec3> candidates;
    std::mt19937 rng(4242);
    std::normal_distribution<double> g(0.0, 1.0);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const std::size_t stride = std::max<std::size_t>(1, dense.size() / 3000);
    for (std::size_t i = 0; i < dense.size(); i += stride) {
        const Vec3 c = dense.centers.row(Eigen::Index(i)).transpose();
        candidates.push_back(c);
        Vec3 d(g(rng), g(rng), g(rng));
        candidates.push_back(c + std::cbrt(u(rng)) * dense.radii[Eigen::Index(i)] * d.normalized());
    }
    Vec3 lo, hi;
    mesh_bounds(mesh, lo, hi);
    for (int k = 0; k < 6000; ++k)
        candidates.push_back(lo + Vec3(u(rng), u(rng), u(rng)).cwiseProduct(hi - lo));
    std::vector<char> in_mesh(candidates.size());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, candidates.size(), 64), [&](const auto& r) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) in_mesh[i] = winding_number(mesh, candidates[i]) > 0.5;
    });
    std::size_t interior = 0, interior_out = 0;
    for (std::size_t i = 0; i < candidates.size(); ++i) {
        if (!in_mesh[i]) continue;
        ++interior;
        if (!with_tiny.inside(candidates[i]) && ++interior_out <= 3)
            ADD_FAILURE() << "interior point " << candidates[i].transpose() << " is outside the conservative union";
    }
    EXPECT_GT(interior, 3000u) << "too few interior points for the check to mean anything";
    EXPECT_EQ(interior_out, 0u) << interior_out << " of " << interior << " interior points outside";
}

TEST(FitSpheres, ConservativeFitContainsTheSurfaceAndTheSolid) {
    const auto& fit = hand_fit(48, true);
    EXPECT_EQ(fit.spheres.size(), 48u);
    expect_contains_the_solid(fit);
    // Containment costs distance, but the measured one is still bounded (loosely).
    EXPECT_LT(fit.distance.hausdorff, 0.1 * hand_diagonal());
}

TEST(FitSpheres, ConservativeFitWithFewSamplesStillContainsTheSolid) {
    // 1000 samples: a spacing of about 3% of the diagonal, so the "plus the sample spacing"
    // part of the promise carries the containment between samples.
    const auto& fit = hand_fit(16, true, 1000);
    EXPECT_EQ(fit.spheres.size(), 16u);
    EXPECT_GT(fit.sample_spacing, 0.01 * hand_diagonal());
    expect_contains_the_solid(fit);
}

TEST(FitSpheres, BadInputIsAnError) {
    const auto& mesh = hand_mesh();
    const auto& dense = dense_hand();
    const double diag = hand_diagonal();
    FitOptions o;
    o.count = 8;
    o.refine_iterations = 2;

    FitOptions zero = o;
    zero.count = 0;
    EXPECT_THROW(fit_spheres(mesh, dense, zero), Error);
    EXPECT_THROW(fit_spheres(mesh, SphereSet{}, o), Error);

    SphereSet nan_centre = dense;
    nan_centre.centers(3, 1) = std::nan("");
    EXPECT_THROW(fit_spheres(mesh, nan_centre, o), Error);

    SphereSet outside = dense;
    outside.centers.col(0).array() += 10 * diag;
    EXPECT_THROW(fit_spheres(mesh, outside, o), Error);

    SphereSet few;
    few.centers = dense.centers.topRows(5);
    few.radii = dense.radii.head(5);
    EXPECT_THROW(fit_spheres(mesh, few, o), Error);  // 5 candidates for 8 spheres

    EXPECT_THROW(fit_spheres(TriangleMesh{}, dense, o), Error);
    TriangleMesh nan_mesh = mesh;
    nan_mesh.vertices[0].x() = std::nan("");
    EXPECT_THROW(fit_spheres(nan_mesh, dense, o), Error);

    // An open mesh bounds no solid: "inside" means nothing.
    TriangleMesh open = mesh;
    open.triangles.erase(open.triangles.begin() + 10, open.triangles.begin() + 14);
    EXPECT_THROW(fit_spheres(open, dense, o), Error);
}

}  // namespace
}  // namespace uos
