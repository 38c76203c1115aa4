// Shape distances (thesis 6.4.2) order models as a person would and are stable to boundary
// noise after simplification (thesis 6.4.3).
#include <gtest/gtest.h>

#include <random>

#include "test_support.h"
#include "uos/match/shape_distance.h"

using namespace uos;
using namespace uos::test;

namespace {

/// The hand with every vertex moved by Gaussian noise of @p fraction of the bounding box's
/// smallest side (boundary noise), then converted and fitted to 100 spheres (thesis 6.4.3).
SphereSet noisy_hand(double fraction, unsigned seed) {
    TriangleMesh m = hand_mesh();
    Vec3 lo, hi;
    mesh_bounds(m, lo, hi);
    const double sigma = fraction * (hi - lo).minCoeff();
    std::mt19937 rng(seed);
    std::normal_distribution<double> g(0.0, sigma);
    for (auto& v : m.vertices) v += Vec3(g(rng), g(rng), g(rng));
    return fitted_spheres(m, 64, 100);
}

const SphereSet& hand_100() {
    static const SphereSet s = fitted_spheres(hand_mesh(), 64, 100);
    return s;
}

}  // namespace

TEST(ShapeDistance, OrdersAsAPersonWould) {
    const SphereSet knot = fitted_spheres(read_mesh(cgal_mesh("knot1.off")), 64, 100);
    const SphereSet bunny = fitted_spheres(read_mesh(cgal_mesh("bunny00.off")), 64, 100);
    const SphereSet noisy = noisy_hand(0.005, 1);
    const Eigen::MatrixXd d = distance_matrix({hand_100(), noisy, bunny, knot});
    // Symmetric, zero diagonal, and each entry is the pair's shape distance.
    EXPECT_LT((d - d.transpose()).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT(d.diagonal().cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_NEAR(d(0, 3), shape_distance(hand_100(), knot), 1e-12);
    // The hand is closest to its noisy copy, far from the knot.
    EXPECT_LT(d(0, 1), d(0, 2));
    EXPECT_LT(d(0, 1), d(0, 3));
    EXPECT_LT(d(0, 1), 0.5 * d(0, 3));
    std::printf("    hand vs noisy hand %.4f, bunny %.4f, knot %.4f\n", d(0, 1), d(0, 2), d(0, 3));
}

TEST(ShapeDistance, NearlyFlatUnderBoundaryNoiseAfterSimplification) {
    // Thesis 6.4.3 / figure 6.53: noise from 0.1% to 1% of the smallest bounding-box side.
    const SphereSet knot = fitted_spheres(read_mesh(cgal_mesh("knot1.off")), 64, 100);
    const double far = shape_distance(hand_100(), knot);
    std::vector<double> d;
    for (const double f : {0.001, 0.0025, 0.005, 0.01}) d.push_back(shape_distance(hand_100(), noisy_hand(f, 3)));
    const double lo = *std::min_element(d.begin(), d.end()), hi = *std::max_element(d.begin(), d.end());
    EXPECT_LT(hi, 1.6 * lo);      // a tenfold growth of the noise barely moves it
    EXPECT_LT(hi, 0.5 * far);     // and it stays far below a different shape's
    std::printf("    noise 0.1%% / 0.25%% / 0.5%% / 1%%: %.4f %.4f %.4f %.4f (knot %.4f)\n", d[0], d[1], d[2], d[3], far);
}
