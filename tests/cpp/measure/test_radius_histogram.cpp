// Radius histograms (uos/measure/radius_histogram.h): equal-width bins over the radii's range
// that count every radius once (the largest in the last bin), checked against a direct count.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "uos/core/error.h"
#include "uos/measure/radius_histogram.h"

namespace uos {
namespace {

TEST(RadiusHistogram, EqualBinsCountEveryRadiusOnce) {
    std::mt19937_64 rng(5);
    std::lognormal_distribution<double> size(0.0, 0.7);
    Eigen::VectorXd r(5000);
    for (Eigen::Index i = 0; i < r.size(); ++i) r[i] = size(rng);
    for (int bins : {1, 7, 32}) {
        const auto h = radius_histogram(r, bins);
        ASSERT_EQ(h.edges.size(), std::size_t(bins) + 1);
        ASSERT_EQ(h.counts.size(), std::size_t(bins));
        EXPECT_EQ(h.edges.front(), r.minCoeff());
        EXPECT_EQ(h.edges.back(), r.maxCoeff());
        const double width = (r.maxCoeff() - r.minCoeff()) / bins;
        std::uint64_t total = 0;
        for (int b = 0; b < bins; ++b) {
            EXPECT_NEAR(h.edges[std::size_t(b) + 1] - h.edges[std::size_t(b)], width, 1e-12 * r.maxCoeff());
            // Direct count: [edge_b, edge_b+1), the last bin closed.
            std::uint64_t n = 0;
            for (Eigen::Index i = 0; i < r.size(); ++i)
                n += r[i] >= h.edges[std::size_t(b)] &&
                     (b == bins - 1 ? r[i] <= h.edges.back() : r[i] < h.edges[std::size_t(b) + 1]);
            EXPECT_EQ(h.counts[std::size_t(b)], n) << "bin " << b;
            total += h.counts[std::size_t(b)];
        }
        EXPECT_EQ(total, std::uint64_t(r.size()));
    }
}

TEST(RadiusHistogram, EqualRadiiEmptyInputAndBadInput) {
    const auto same = radius_histogram(Eigen::VectorXd::Constant(9, 0.5), 4);
    ASSERT_EQ(same.counts.size(), 4u);
    EXPECT_EQ(same.counts[0], 9u);  // no width: everything in the first bin
    EXPECT_TRUE(radius_histogram(Eigen::VectorXd(), 8).counts.empty());
    EXPECT_THROW(radius_histogram(Eigen::VectorXd::Ones(3), 0), Error);
    // A count of bins is a histogram's, not an allocation of any size.
    EXPECT_EQ(radius_histogram(Eigen::VectorXd::Ones(3), kMaxHistogramBins).counts.size(),
              std::size_t(kMaxHistogramBins));
    EXPECT_THROW(radius_histogram(Eigen::VectorXd::Ones(3), kMaxHistogramBins + 1), Error);
    EXPECT_THROW(radius_histogram(Eigen::VectorXd::Ones(3), 2147483647), Error);
    Eigen::VectorXd bad = Eigen::VectorXd::Ones(3);
    bad[1] = std::nan("");
    EXPECT_THROW(radius_histogram(bad, 4), Error);
}

}  // namespace
}  // namespace uos
