#include "uos/core/sphere_set.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <tuple>
#include <unordered_set>

#include "uos/core/error.h"

namespace uos {

void validate_spheres(const SphereSet& s, const std::string& what) {
    if (s.centers.rows() != s.radii.size())
        throw Error(what + ": " + std::to_string(s.centers.rows()) + " centres but " + std::to_string(s.radii.size()) +
                    " radii");
    for (Eigen::Index i = 0; i < s.radii.size(); ++i) {
        if (!s.centers.row(i).allFinite())
            throw Error(what + ": sphere " + std::to_string(i) + " has a NaN or infinite centre");
        if (!(s.radii[i] > 0) || !std::isfinite(s.radii[i]))
            throw Error(what + ": sphere " + std::to_string(i) + " has radius " + std::to_string(s.radii[i]) +
                        "; radii must be positive and finite");
    }
}

SphereSet make_sphere_set(const std::vector<Vec3>& centers, const std::vector<double>& radii) {
    SphereSet s;
    const Eigen::Index n = static_cast<Eigen::Index>(radii.size());
    s.centers.resize(n, 3);
    s.radii.resize(n);
    for (Eigen::Index i = 0; i < n; ++i) {
        s.centers.row(i) = centers[static_cast<std::size_t>(i)].transpose();
        s.radii[i] = radii[static_cast<std::size_t>(i)];
    }
    return s;
}

SphereSet filter_min_radius(const SphereSet& spheres, double min_radius) {
    std::vector<Eigen::Index> keep;
    keep.reserve(spheres.size());
    for (Eigen::Index i = 0; i < spheres.radii.size(); ++i)
        if (spheres.radii[i] >= min_radius) keep.push_back(i);
    SphereSet out;
    out.centers.resize(static_cast<Eigen::Index>(keep.size()), 3);
    out.radii.resize(static_cast<Eigen::Index>(keep.size()));
    for (std::size_t k = 0; k < keep.size(); ++k) {
        out.centers.row(static_cast<Eigen::Index>(k)) = spheres.centers.row(keep[k]);
        out.radii[static_cast<Eigen::Index>(k)] = spheres.radii[keep[k]];
    }
    return out;
}

SphereSet merge_concentric(const SphereSet& spheres, std::vector<std::uint32_t>* representative) {
    const Eigen::Index n = spheres.radii.size();
    if (std::size_t(n) >= std::size_t(std::numeric_limits<std::uint32_t>::max()))
        throw Error("too many spheres (" + std::to_string(n) + ")");
    const auto& c = spheres.centers;
    const auto& r = spheres.radii;
    std::vector<Eigen::Index> order(static_cast<std::size_t>(n));
    std::iota(order.begin(), order.end(), Eigen::Index(0));
    std::sort(order.begin(), order.end(), [&](Eigen::Index a, Eigen::Index b) {
        return std::make_tuple(c(a, 0), c(a, 1), c(a, 2), a) < std::make_tuple(c(b, 0), c(b, 1), c(b, 2), b);
    });
    // best[i]: the input index of the largest sphere with i's centre.
    std::vector<Eigen::Index> best(static_cast<std::size_t>(n));
    for (std::size_t k = 0; k < order.size();) {
        std::size_t end = k + 1;
        Eigen::Index top = order[k];
        while (end < order.size() && c.row(order[end]) == c.row(order[k])) {
            if (r[order[end]] > r[top]) top = order[end];  // ties keep the lowest index
            ++end;
        }
        for (std::size_t q = k; q < end; ++q) best[static_cast<std::size_t>(order[q])] = top;
        k = end;
    }
    std::vector<std::uint32_t> slot(static_cast<std::size_t>(n), 0);
    std::vector<Eigen::Index> keep;
    for (Eigen::Index i = 0; i < n; ++i)
        if (best[static_cast<std::size_t>(i)] == i) {
            slot[static_cast<std::size_t>(i)] = static_cast<std::uint32_t>(keep.size());
            keep.push_back(i);
        }
    SphereSet out;
    out.centers.resize(static_cast<Eigen::Index>(keep.size()), 3);
    out.radii.resize(static_cast<Eigen::Index>(keep.size()));
    for (std::size_t k = 0; k < keep.size(); ++k) {
        out.centers.row(static_cast<Eigen::Index>(k)) = c.row(keep[k]);
        out.radii[static_cast<Eigen::Index>(k)] = r[keep[k]];
    }
    if (representative) {
        representative->resize(static_cast<std::size_t>(n));
        for (Eigen::Index i = 0; i < n; ++i)
            (*representative)[static_cast<std::size_t>(i)] = slot[static_cast<std::size_t>(best[static_cast<std::size_t>(i)])];
    }
    return out;
}

namespace {

struct CellHash {
    std::size_t operator()(const std::array<std::int64_t, 3>& k) const {
        std::uint64_t h = 1469598103934665603ull;
        for (const std::int64_t x : k) h = (h ^ std::uint64_t(x)) * 1099511628211ull;
        return std::size_t(h ^ (h >> 29));
    }
};

}  // namespace

SphereSet merge_within(const SphereSet& spheres, double tolerance, std::vector<std::uint32_t>* kept) {
    auto all = [&] {
        if (kept) {
            kept->resize(spheres.size());
            std::iota(kept->begin(), kept->end(), std::uint32_t(0));
        }
        return spheres;
    };
    if (!(tolerance > 0) || !std::isfinite(tolerance) || spheres.size() < 2) return all();
    if (spheres.size() >= std::size_t(std::numeric_limits<std::uint32_t>::max()))
        throw Error("too many spheres (" + std::to_string(spheres.size()) + ")");
    const double cell = tolerance / std::sqrt(3.0);
    const double limit = 1e18;  // cell indices stay well inside int64
    for (Eigen::Index i = 0; i < spheres.radii.size(); ++i)
        if (!(spheres.centers.row(i).cwiseAbs().maxCoeff() / cell < limit)) return all();
    std::vector<Eigen::Index> order(spheres.size());
    std::iota(order.begin(), order.end(), Eigen::Index(0));
    std::stable_sort(order.begin(), order.end(),
                     [&](Eigen::Index a, Eigen::Index b) { return spheres.radii[a] > spheres.radii[b]; });
    std::unordered_set<std::array<std::int64_t, 3>, CellHash> taken;
    taken.reserve(spheres.size());
    std::vector<Eigen::Index> keep;
    for (const Eigen::Index i : order) {
        std::array<std::int64_t, 3> key;
        for (int d = 0; d < 3; ++d) key[std::size_t(d)] = std::int64_t(std::floor(spheres.centers(i, d) / cell));
        // A sphere whose cell already holds a kept one is no larger and its centre lies
        // within cell * sqrt(3) = tolerance of that one's: it is inside that one grown by
        // the tolerance.
        if (taken.insert(key).second) keep.push_back(i);
    }
    if (keep.size() == spheres.size()) return all();
    std::sort(keep.begin(), keep.end());
    if (kept) kept->assign(keep.begin(), keep.end());
    SphereSet out;
    out.centers.resize(Eigen::Index(keep.size()), 3);
    out.radii.resize(Eigen::Index(keep.size()));
    for (std::size_t k = 0; k < keep.size(); ++k) {
        out.centers.row(Eigen::Index(k)) = spheres.centers.row(keep[k]);
        out.radii[Eigen::Index(k)] = spheres.radii[keep[k]];
    }
    return out;
}

void sort_canonical(SphereSet& spheres) {
    const Eigen::Index n = spheres.radii.size();
    std::vector<Eigen::Index> order(static_cast<std::size_t>(n));
    std::iota(order.begin(), order.end(), Eigen::Index(0));
    const auto& c = spheres.centers;
    const auto& r = spheres.radii;
    std::sort(order.begin(), order.end(), [&](Eigen::Index a, Eigen::Index b) {
        return std::make_tuple(c(a, 0), c(a, 1), c(a, 2), r[a]) <
               std::make_tuple(c(b, 0), c(b, 1), c(b, 2), r[b]);
    });
    SphereSet sorted;
    sorted.centers.resize(n, 3);
    sorted.radii.resize(n);
    for (Eigen::Index k = 0; k < n; ++k) {
        sorted.centers.row(k) = c.row(order[static_cast<std::size_t>(k)]);
        sorted.radii[k] = r[order[static_cast<std::size_t>(k)]];
    }
    spheres = std::move(sorted);
}

}  // namespace uos
