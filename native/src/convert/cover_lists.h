// The budget fit's cover lists (internal): for each candidate ball, the surface samples
// near it, read at any cover distance.
#pragma once
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include "convert/fit_support.h"
#include "convert/point_grid.h"

namespace uos::detail {

/// For each candidate, the samples within delta_max of its ball, in buckets by distance
/// (CSR): a cover at any delta <= delta_max reads the buckets below delta's whole and
/// delta's own bucket entry by entry. A bucket is a monotone function of the (float)
/// distance, so this reads exactly the samples a list sorted by distance would hold in its
/// prefix, at the cost of a counting sort instead of a comparison sort. delta_max must be > 0
/// (the fit's cover distances are).
class CoverLists {
public:
    static constexpr std::size_t kBuckets = 128;

    CoverLists(const std::vector<Ball>& cand, const PointGrid& grid, double delta_max)
        : scale_(double(kBuckets) / std::max(delta_max, std::numeric_limits<double>::min())) {
        std::vector<std::vector<std::pair<float, std::uint32_t>>> per(cand.size());
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cand.size(), 32), [&](const auto& range) {
            for (std::size_t j = range.begin(); j != range.end(); ++j)
                grid.for_each_in_ball(cand[j].c, cand[j].r + delta_max, [&](std::uint32_t i) {
                    per[j].push_back({float(std::max(0.0, (grid.point(i) - cand[j].c).norm() - cand[j].r)), i});
                });
        });
        start_.assign(cand.size() + 1, 0);
        for (std::size_t j = 0; j < cand.size(); ++j) start_[j + 1] = start_[j] + per[j].size();
        excess_.resize(start_.back());
        sample_.resize(start_.back());
        bucket_.assign(cand.size() * (kBuckets + 1), 0);
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cand.size(), 32), [&](const auto& range) {
            for (std::size_t j = range.begin(); j != range.end(); ++j) {
                std::size_t* b = &bucket_[j * (kBuckets + 1)];
                for (const auto& e : per[j]) ++b[bucket(e.first) + 1];
                b[0] = start_[j];
                for (std::size_t k = 0; k < kBuckets; ++k) b[k + 1] += b[k];
                std::vector<std::size_t> fill(b, b + kBuckets);
                for (const auto& e : per[j]) {
                    const std::size_t at = fill[bucket(e.first)]++;
                    excess_[at] = e.first;
                    sample_[at] = e.second;
                }
                std::vector<std::pair<float, std::uint32_t>>().swap(per[j]);
            }
        });
    }
    std::size_t size() const { return start_.size() - 1; }
    /// The number of samples within delta of candidate j's ball.
    std::size_t count(std::size_t j, double delta) const {
        std::size_t n = 0;
        const std::size_t end = visit(j, delta, [&](std::uint32_t) { ++n; });
        return end - start_[j] + n;
    }
    /// Call f(sample) for the samples within delta of candidate j's ball.
    template <class F>
    void for_each(std::size_t j, double delta, F&& f) const {
        const std::size_t whole = visit(j, delta, f);
        for (std::size_t k = start_[j]; k < whole; ++k) f(sample_[k]);
    }

private:
    std::size_t bucket(float e) const { return std::min(kBuckets - 1, std::size_t(double(e) * scale_)); }
    /// Calls f for the samples of delta's own bucket within delta; returns where that bucket
    /// starts (the buckets before it are within delta whole).
    template <class F>
    std::size_t visit(std::size_t j, double delta, F&& f) const {
        const float d = float(delta);
        const std::size_t k = bucket(d);
        const std::size_t* b = &bucket_[j * (kBuckets + 1)];
        for (std::size_t m = b[k]; m < b[k + 1]; ++m)
            if (excess_[m] <= d) f(sample_[m]);
        return b[k];
    }
    double scale_;
    std::vector<std::size_t> start_;
    std::vector<std::size_t> bucket_;  // per candidate, kBuckets + 1 offsets into excess_ / sample_
    std::vector<float> excess_;
    std::vector<std::uint32_t> sample_;
};

}  // namespace uos::detail
