#include "uos/measure/radius_histogram.h"

#include <algorithm>

#include "uos/core/error.h"

namespace uos {

RadiusHistogram radius_histogram(const Eigen::VectorXd& radii, int bins) {
    if (bins < 1 || bins > kMaxHistogramBins)
        throw Error("radius histogram: bins must be 1 to " + std::to_string(kMaxHistogramBins) + ", got " +
                    std::to_string(bins));
    RadiusHistogram h;
    if (radii.size() == 0) return h;
    if (!radii.allFinite()) throw Error("radius histogram: a radius is NaN or infinite");
    const double lo = radii.minCoeff();
    const double hi = radii.maxCoeff();
    const double width = (hi - lo) / bins;
    h.edges.resize(static_cast<std::size_t>(bins) + 1);
    for (int b = 0; b <= bins; ++b) h.edges[static_cast<std::size_t>(b)] = lo + width * b;
    h.edges.back() = hi;
    h.counts.assign(static_cast<std::size_t>(bins), 0);
    for (Eigen::Index i = 0; i < radii.size(); ++i) {
        int b = width > 0 ? static_cast<int>((radii[i] - lo) / width) : 0;
        b = std::clamp(b, 0, bins - 1);
        ++h.counts[static_cast<std::size_t>(b)];
    }
    return h;
}

}  // namespace uos
