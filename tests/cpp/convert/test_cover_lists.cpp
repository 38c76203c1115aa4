// The budget fit's cover lists (native/src/convert/cover_lists.h, internal): at any cover
// distance up to the lists' own, a candidate reads exactly the samples within that distance
// of its ball (as the fit's float distances compare), and counts as many.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

#include "convert/cover_lists.h"

namespace uos::detail {
namespace {

TEST(CoverLists, EveryDistanceReadsTheSamplesWithinIt) {
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::vector<Vec3> samples;
    for (int i = 0; i < 6000; ++i) samples.emplace_back(u(rng), u(rng), 0.3 * u(rng));
    std::vector<Ball> cand;
    for (int j = 0; j < 60; ++j) cand.push_back({Vec3(u(rng), u(rng), 0.2 * u(rng)), 0.02 + 0.2 * (0.5 + 0.5 * u(rng))});
    cand.push_back({samples[5], 1e-3});  // a ball round a sample: that sample is 0 from it
    const PointGrid grid(samples, 0.1);
    const double delta_max = 0.4;
    const CoverLists lists(cand, grid, delta_max);
    ASSERT_EQ(lists.size(), cand.size());
    std::vector<double> deltas = {0.0, 1e-4, delta_max, delta_max / CoverLists::kBuckets,
                                  3 * delta_max / CoverLists::kBuckets};
    for (int k = 0; k < 40; ++k) deltas.push_back(delta_max * (0.5 + 0.5 * u(rng)));
    for (std::size_t j = 0; j < cand.size(); ++j) {
        // Exact float distances of some samples as deltas too: the sample on the bound is held.
        for (std::size_t i = 0; i < samples.size(); i += 997)
            deltas.push_back(double(float(std::max(0.0, (samples[i] - cand[j].c).norm() - cand[j].r))));
        for (double delta : deltas) {
            if (delta > delta_max) continue;
            std::vector<std::uint32_t> want;
            for (std::size_t i = 0; i < samples.size(); ++i) {
                const double d = (samples[i] - cand[j].c).norm();
                if (d > cand[j].r + delta_max) continue;  // not in the lists at all
                if (float(std::max(0.0, d - cand[j].r)) <= float(delta)) want.push_back(std::uint32_t(i));
            }
            std::vector<std::uint32_t> got;
            lists.for_each(j, delta, [&](std::uint32_t i) { got.push_back(i); });
            std::sort(got.begin(), got.end());
            ASSERT_EQ(got, want) << "candidate " << j << " delta " << delta;
            EXPECT_EQ(lists.count(j, delta), want.size()) << "candidate " << j << " delta " << delta;
        }
    }
}

}  // namespace
}  // namespace uos::detail
