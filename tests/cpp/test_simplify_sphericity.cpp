// Sphericity clustering (thesis 4.2.2): containment, sphericity of every cluster,
// monotone counts, on a dense model of a real mesh.
#include <gtest/gtest.h>

#include "test_support.h"
#include "uos/convert.h"
#include "uos/error.h"
#include "uos/simplify_sphericity.h"

namespace uos {
namespace {

const SphereSet& dense_hand() {
    static const SphereSet s = [] {
        ConvertOptions o;
        o.resolution = 48;
        return convert_mesh(read_mesh(test::cgal_mesh("hand.off")), o).spheres;
    }();
    return s;
}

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
