#include "uos/simplify.h"

#include <cmath>
#include <cstdlib>
#include <string>

#include "uos/error.h"
#include "uos/redundant_spheres.h"
#include "uos/simplify_sphericity.h"

namespace uos {
namespace {

SimplifyResult finish(const SphereSet& input, ClusterResult clusters, bool remove_redundant,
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
    }
    (void)input;
    return r;
}

/// Count mode: bisect log(1 - sigma); the count grows with sigma.
SimplifyResult simplify_to_count(const SphereSet& spheres, double target, bool remove_redundant,
                                 const Progress& progress) {
    if (!(target >= 1.0) || target != std::floor(target) || target > 1e12)
        throw Error("the target count must be a whole number >= 1, got " + std::to_string(target));
    const auto n = static_cast<std::size_t>(target);
    auto trial = [&](double sigma) {
        return finish(spheres, cluster_by_sphericity(spheres, sigma), remove_redundant, Progress{});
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
    // u = log(1 - sigma): u_hi (sigma ~ 1) gives many spheres, u_lo (sigma = 0.001) few.
    double u_hi = std::log(1e-9), u_lo = std::log(0.999);
    SimplifyResult best = std::move(most);
    for (int it = 0; it < 48; ++it) {
        const double u = 0.5 * (u_lo + u_hi);
        SimplifyResult r = trial(1.0 - std::exp(u));
        progress.report("cluster", double(it + 1) / 48.0);
        if (gap(r) < gap(best) || (gap(r) == gap(best) && r.spheres.size() < best.spheres.size()))
            best = std::move(r);
        if (gap(best) == 0) break;
        if (r.spheres.size() > n) u_hi = u;
        else u_lo = u;
        if (std::abs(u_hi - u_lo) < 1e-12) break;
    }
    if (gap(best) > 0.01 * double(n))
        throw Error("no sphericity gives " + std::to_string(n) + " spheres within 1%; the nearest gives " +
                    std::to_string(best.spheres.size()));
    progress.report("cluster", 1.0);
    return best;
}

}  // namespace

SimplifyResult simplify_spheres(const SphereSet& spheres, const SimplifyOptions& options, const Progress& progress) {
    switch (options.mode) {
        case SimplifyMode::Sphericity:
            return finish(spheres, cluster_by_sphericity(spheres, options.value, progress), options.remove_redundant,
                          progress);
        case SimplifyMode::Tolerance:
            return finish(spheres, cluster_by_tolerance(spheres, options.value, progress), options.remove_redundant,
                          progress);
        case SimplifyMode::Count:
            return simplify_to_count(spheres, options.value, options.remove_redundant, progress);
    }
    throw Error("unknown simplification mode");
}

}  // namespace uos
