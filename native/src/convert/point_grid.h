// A uniform grid over points for ball range queries (internal to the budget fit).
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <vector>

#include "uos/core/sphere_set.h"

namespace uos::detail {

/// A uniform grid over points for ball range queries: the points sorted by cell (CSR), each
/// cell @p cell wide. It refers to @p points, which must outlive it.
class PointGrid {
public:
    PointGrid(const std::vector<Vec3>& points, double cell) : points_(points), cell_(cell) {
        lo_ = hi_ = points.front();
        for (const auto& p : points) {
            lo_ = lo_.cwiseMin(p);
            hi_ = hi_.cwiseMax(p);
        }
        for (int d = 0; d < 3; ++d) dims_[d] = std::max(1, int(std::floor((hi_[d] - lo_[d]) / cell_)) + 1);
        const std::size_t cells = std::size_t(dims_[0]) * std::size_t(dims_[1]) * std::size_t(dims_[2]);
        start_.assign(cells + 1, 0);
        std::vector<std::size_t> key(points.size());
        for (std::size_t i = 0; i < points.size(); ++i) {
            key[i] = index_of(points[i]);
            ++start_[key[i] + 1];
        }
        std::partial_sum(start_.begin(), start_.end(), start_.begin());
        items_.resize(points.size());
        std::vector<std::size_t> fill(start_.begin(), start_.end() - 1);
        for (std::size_t i = 0; i < points.size(); ++i) items_[fill[key[i]]++] = std::uint32_t(i);
    }

    /// Call f(i) for every point within @p radius of @p c.
    template <class F>
    void for_each_in_ball(const Vec3& c, double radius, F&& f) const {
        int lo[3], hi[3];
        if (!cells_of_ball(c, radius, lo, hi)) return;
        const double r2 = radius * radius;
        for (int z = lo[2]; z <= hi[2]; ++z)
            for (int y = lo[1]; y <= hi[1]; ++y) {
                const std::size_t row = (std::size_t(z) * std::size_t(dims_[1]) + std::size_t(y)) * std::size_t(dims_[0]);
                for (std::size_t k = start_[row + std::size_t(lo[0])]; k < start_[row + std::size_t(hi[0]) + 1]; ++k) {
                    const std::uint32_t i = items_[k];
                    if ((points_[i] - c).squaredNorm() <= r2) f(i);
                }
            }
    }

    /// The number of points within @p radius of @p c, as for_each_in_ball would count them:
    /// along each row of cells, the run of cells the ball holds whole (with room to spare, a
    /// relative 1e-9 of radius^2, far above the rounding of a point's cell) is counted from
    /// the cell offsets, and only the cells at its ends are visited point by point.
    std::size_t count_in_ball(const Vec3& c, double radius) const {
        int lo[3], hi[3];
        if (!cells_of_ball(c, radius, lo, hi)) return 0;
        const double r2 = radius * radius, inner = r2 * (1 - 1e-9);
        // The largest squared offset from c over cell i's extent along axis d.
        auto far = [&](int d, int i) {
            const double a = lo_[d] + i * cell_ - c[d], b = a + cell_;
            return std::max(a * a, b * b);
        };
        std::size_t n = 0;
        for (int z = lo[2]; z <= hi[2]; ++z) {
            const double fz = far(2, z);
            for (int y = lo[1]; y <= hi[1]; ++y) {
                const double rest = inner - fz - far(1, y);
                const std::size_t row = (std::size_t(z) * std::size_t(dims_[1]) + std::size_t(y)) * std::size_t(dims_[0]);
                // The whole cells: a run around c's own, trimmed until both ends pass the exact test
                // (the cells between them are nearer c).
                int xa = hi[0] + 1, xb = hi[0];
                if (rest >= 0) {
                    const double w = std::sqrt(rest);
                    xa = std::max(lo[0], int(std::ceil((c.x() - w - lo_.x()) / cell_)));
                    xb = std::min(hi[0], int(std::floor((c.x() + w - lo_.x()) / cell_)) - 1);
                    while (xa <= xb && far(0, xa) > rest) ++xa;
                    while (xa <= xb && far(0, xb) > rest) --xb;
                    if (xa > xb) xa = hi[0] + 1, xb = hi[0];
                    else n += start_[row + std::size_t(xb) + 1] - start_[row + std::size_t(xa)];
                }
                auto visit = [&](int x0, int x1) {
                    for (std::size_t m = start_[row + std::size_t(x0)]; m < start_[row + std::size_t(x1) + 1]; ++m)
                        n += (points_[items_[m]] - c).squaredNorm() <= r2;
                };
                if (xa > lo[0]) visit(lo[0], std::min(xa, hi[0] + 1) - 1);
                if (xb < hi[0] && xa <= xb) visit(xb + 1, hi[0]);
            }
        }
        return n;
    }

    const Vec3& point(std::uint32_t i) const { return points_[i]; }

private:
    /// The cells (inclusive index ranges) that the ball's bounding box meets; false when none.
    bool cells_of_ball(const Vec3& c, double radius, int lo[3], int hi[3]) const {
        for (int d = 0; d < 3; ++d) {
            lo[d] = std::max(0, int(std::floor((c[d] - radius - lo_[d]) / cell_)));
            hi[d] = std::min(dims_[d] - 1, int(std::floor((c[d] + radius - lo_[d]) / cell_)));
            if (lo[d] > hi[d]) return false;
        }
        return true;
    }
    std::size_t index_of(const Vec3& p) const {
        std::size_t idx[3];
        for (int d = 0; d < 3; ++d)
            idx[d] = std::size_t(std::clamp(int(std::floor((p[d] - lo_[d]) / cell_)), 0, dims_[d] - 1));
        return (idx[2] * std::size_t(dims_[1]) + idx[1]) * std::size_t(dims_[0]) + idx[0];
    }
    const std::vector<Vec3>& points_;
    double cell_;
    Vec3 lo_, hi_;
    int dims_[3];
    std::vector<std::size_t> start_;
    std::vector<std::uint32_t> items_;
};

}  // namespace uos::detail
