#include "uos/simplify/simplify.h"

#include <algorithm>
#include <optional>
#include <cmath>
#include <limits>
#include <cstdlib>
#include <string>

#include "uos/core/error.h"
#include "uos/simplify/redundant_spheres.h"
#include "uos/simplify/simplify_sphericity.h"

namespace uos {
namespace {

SimplifyResult finish(ClusterResult clusters, bool remove_redundant,
                      const Progress& progress) {
    SimplifyResult r;
    r.cluster = std::move(clusters.cluster);
    r.cluster_count = clusters.spheres.size();
    r.sigma = clusters.sigma;
    r.error_bound = clusters.added_error_bound;
    if (remove_redundant && clusters.spheres.size() > 1) {
        r.spheres = remove_redundant_spheres(clusters.spheres, nullptr, progress);
        r.redundant_removed = clusters.spheres.size() - r.spheres.size();
    } else {
        r.spheres = std::move(clusters.spheres);
        progress.report("cluster", 1.0);  // the removal's part of the whole, skipped
    }
    return r;
}

constexpr std::size_t kMergeLimit = 4000;  ///< merge_to_count is quadratic per merge

/// Merge the closest-fitting pairs of spheres until @p r holds @p n (brute force over pairs).
void merge_to_count(SimplifyResult& r, std::size_t n) {
    std::vector<Vec3> c;
    std::vector<double> rad;
    for (std::size_t i = 0; i < r.spheres.size(); ++i) {
        c.push_back(r.spheres.centers.row(Eigen::Index(i)).transpose());
        rad.push_back(r.spheres.radii[Eigen::Index(i)]);
    }
    auto enclose = [](const Vec3& ca, double ra, const Vec3& cb, double rb, Vec3& cm, double& rm) {
        const double d = (cb - ca).norm();
        if (d + rb <= ra) { cm = ca; rm = ra; return; }
        if (d + ra <= rb) { cm = cb; rm = rb; return; }
        rm = 0.5 * (d + ra + rb);
        cm = ca + (rm - ra) / d * (cb - ca);
    };
    // reach[i]: how far sphere i may reach beyond its members' union, over what the
    // clustering's bound already states. A merged sphere lies within 2 x growth of the
    // larger of the two, so its reach is that one's plus 2 x growth.
    std::vector<double> reach(c.size(), 0.0);
    while (c.size() > n) {
        double best_growth = std::numeric_limits<double>::infinity();
        std::size_t bi = 0, bj = 1;
        for (std::size_t i = 0; i < c.size(); ++i)
            for (std::size_t j = i + 1; j < c.size(); ++j) {
                const double d = (c[j] - c[i]).norm();
                const double growth = std::max(0.0, 0.5 * (d + rad[i] + rad[j]) - std::max(rad[i], rad[j]));
                if (growth < best_growth) { best_growth = growth; bi = i; bj = j; }
            }
        Vec3 cm;
        double rm;
        enclose(c[bi], rad[bi], c[bj], rad[bj], cm, rm);
        const std::size_t big = rad[bi] >= rad[bj] ? bi : bj;
        reach[bi] = reach[big] + 2.0 * (rm - rad[big]);
        c[bi] = cm;
        rad[bi] = rm;
        c.erase(c.begin() + std::ptrdiff_t(bj));
        rad.erase(rad.begin() + std::ptrdiff_t(bj));
        reach.erase(reach.begin() + std::ptrdiff_t(bj));
    }
    r.spheres = make_sphere_set(c, rad);
    r.error_bound += *std::max_element(reach.begin(), reach.end());
}

/// Count mode: search log(1 - sigma); the count grows with sigma.
SimplifyResult simplify_to_count(const SphereSet& spheres, double target, bool remove_redundant,
                                 const Progress& progress) {
    if (!(target >= 1.0) || target != std::floor(target) || target > 1e12)
        throw Error("the target count must be a whole number >= 1, got " + std::to_string(target));
    const auto n = static_cast<std::size_t>(target);
    auto trial = [&](double sigma) {
        return finish(cluster_by_sphericity(spheres, sigma), remove_redundant, Progress{});
    };
    SimplifyResult most = trial(1.0);
    if (n >= most.spheres.size()) {
        if (n == most.spheres.size()) return most;
        throw Error("the target count " + std::to_string(n) + " is more than the " +
                    std::to_string(most.spheres.size()) + " spheres this set keeps at sphericity 1");
    }
    auto gap = [n](const SimplifyResult& r) {
        return std::abs(double(r.spheres.size()) - double(n));
    };
    // Search u = log(1 - sigma) (the count falls as u grows) by regula falsi on log(count),
    // kept inside the bracket; stop at a count within 1% of the target (exact when 1% is
    // under one sphere).
    double u_many = std::log(1e-9), c_many = double(most.spheres.size());
    double u_few = std::log(0.999), c_few = 1.0;
    SimplifyResult best = std::move(most);
    // The fewest spheres over the target seen: when the count jumps over the target (many
    // clusters merging at one sphericity, as in a cube's symmetric set), pairs are merged
    // down from it (below) instead of failing.
    std::optional<SimplifyResult> over;
    const double tol = std::floor(0.01 * double(n));
    double u = std::log(0.05);  // sigma 0.95, the thesis's usual value
    for (int it = 0; it < 40; ++it) {
        SimplifyResult r = trial(1.0 - std::exp(u));
        progress.report("cluster", std::min(1.0, double(it + 1) / 12.0));
        const double c = double(r.spheres.size());
        if (r.spheres.size() > n && (!over || r.spheres.size() < over->spheres.size())) over = r;
        if (gap(r) < gap(best) || (gap(r) == gap(best) && r.spheres.size() < best.spheres.size()))
            best = std::move(r);
        if (gap(best) <= tol) break;
        // A few spheres over the target: merging pairs (below) finishes it.
        if (best.spheres.size() > n && best.spheres.size() <= kMergeLimit &&
            best.spheres.size() - n <= std::max<std::size_t>(16, n / 50))
            break;
        if (c > double(n)) { u_many = u; c_many = c; }
        else { u_few = u; c_few = std::max(c, 1.0); }
        if (u_few - u_many < 1e-12) break;
        const double t = (std::log(double(n)) - std::log(c_many)) / (std::log(c_few) - std::log(c_many));
        u = u_many + std::clamp(t, 0.1, 0.9) * (u_few - u_many);
    }
    // No sphericity may give the count exactly (two clusters can merge at once): merge the
    // pair of spheres whose enclosing sphere grows least until it is reached. The merged
    // sphere contains both, so the union still contains the input's; it reaches at most
    // 2 x its growth beyond the larger one, which adds to the error bound.
    if (gap(best) > tol && best.spheres.size() < n && over && over->spheres.size() <= kMergeLimit)
        best = std::move(*over);
    if (best.spheres.size() > n && best.spheres.size() <= kMergeLimit)
        merge_to_count(best, n);
    if (gap(best) > 0.01 * double(n))
        throw Error("no sphericity gives " + std::to_string(n) + " spheres within 1%; the nearest gives " +
                    std::to_string(best.spheres.size()));
    progress.report("cluster", 1.0);
    return best;
}

/// Count mode. Large inputs are first clustered at sphericity kPreSigma (without removing
/// redundant spheres, so the clusters keep their indices), and the count is searched on
/// those clusters: each trial is then fast. Containment carries over (a cluster sphere holds
/// its members) and the two error bounds add up.
constexpr double kPreSigma = 0.98;
constexpr std::size_t kPreClusterAbove = 20000;

SimplifyResult count_mode(const SphereSet& spheres, double target, bool remove_redundant, const Progress& progress) {
    if (spheres.size() > kPreClusterAbove && target >= 1.0 && target < 1e12) {
        ClusterResult pre = cluster_by_sphericity(spheres, kPreSigma);
        if (target <= 0.5 * double(pre.spheres.size())) {
            SimplifyResult r = simplify_to_count(pre.spheres, target, remove_redundant, progress);
            std::vector<std::uint32_t> cluster(spheres.size());
            for (std::size_t i = 0; i < spheres.size(); ++i) cluster[i] = r.cluster[pre.cluster[i]];
            r.cluster = std::move(cluster);
            r.error_bound += pre.added_error_bound;
            return r;
        }
    }
    return simplify_to_count(spheres, target, remove_redundant, progress);
}

}  // namespace

SimplifyResult simplify_spheres(const SphereSet& spheres, const SimplifyOptions& options, const Progress& progress) {
    // The clustering, then the removal of redundant spheres (about as long again).
    const double split = options.remove_redundant ? 0.6 : 1.0;
    const Progress cluster = progress.slice(0.0, split), redundant = progress.slice(split, 1.0);
    progress.report("cluster", 0.0);
    switch (options.mode) {
        case SimplifyMode::Sphericity:
            return finish(cluster_by_sphericity(spheres, options.value, cluster), options.remove_redundant,
                          redundant);
        case SimplifyMode::Tolerance:
            return finish(cluster_by_tolerance(spheres, options.value, cluster), options.remove_redundant,
                          redundant);
        case SimplifyMode::Count:
            return count_mode(spheres, options.value, options.remove_redundant, progress);
    }
    throw Error("unknown simplification mode");
}

}  // namespace uos
