// Private: a parallel loop in batches with a progress report (and so a chance to cancel)
// between them.
#pragma once
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <string>

#include "uos/core/progress.h"

namespace uos::detail {

/// Items per batch: the first batch, the range later batches are sized in, and TBB's grain.
struct BatchSizes {
    std::size_t first = 1024, least = 256, most = 8192, grain = 256;
};

/// @brief Run @p body(i) for i in [0, n) in parallel, in batches, reporting @p stage at
/// fractions from @p from towards @p to between them (not at @p to: the caller reports the
/// end). Batches are sized to take about 0.1 s within @p sizes (items that cost little in one
/// region may cost a hundred times more in the next), so that a cancel is seen soon.
template <class Body>
void parallel_batches(std::size_t n, const std::string& stage, const Progress& progress, const Body& body,
                      double from = 0.0, double to = 1.0, const BatchSizes& sizes = {}) {
    using Clock = std::chrono::steady_clock;
    std::size_t batch = sizes.first;
    for (std::size_t start = 0; start < n;) {
        progress.report(stage, from + (to - from) * double(start) / double(n));
        const std::size_t end = std::min(n, start + batch);
        const auto began = Clock::now();
        tbb::parallel_for(tbb::blocked_range<std::size_t>(start, end, sizes.grain), [&](const auto& r) {
            for (std::size_t i = r.begin(); i != r.end(); ++i) body(i);
        });
        const double seconds = std::chrono::duration<double>(Clock::now() - began).count();
        const double scale = seconds > 0 ? std::clamp(0.1 / seconds, 0.25, 4.0) : 4.0;
        batch = std::clamp<std::size_t>(std::size_t(double(batch) * scale), sizes.least, sizes.most);
        start = end;
    }
}

}  // namespace uos::detail
