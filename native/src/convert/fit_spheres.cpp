#include "uos/convert/fit_spheres.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <Eigen/Dense>
#include <algorithm>
#include <functional>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <queue>
#include <random>
#include <string>

#include "uos/core/error.h"
#include "uos/core/mesh_topology.h"
#include "uos/surface/union_surface.h"
#include "convert/conservative_fit.h"
#include "convert/cover_lists.h"
#include "convert/fit_support.h"
#include "convert/point_grid.h"

namespace uos {
namespace detail {
namespace {

/// Area-weighted random samples of the surface (fixed seed) plus the vertices in use.
std::vector<Vec3> sample_surface(const TriangleMesh& mesh, std::size_t count) {
    std::vector<double> cdf(mesh.triangles.size());
    double total = 0;
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
        const auto& f = mesh.triangles[t];
        total += 0.5 * (mesh.vertices[f[1]] - mesh.vertices[f[0]]).cross(mesh.vertices[f[2]] - mesh.vertices[f[0]]).norm();
        cdf[t] = total;
    }
    std::mt19937_64 rng(12345);
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    std::vector<Vec3> out;
    out.reserve(count + mesh.vertices.size());
    for (std::size_t k = 0; k < count; ++k) {
        const double x = u01(rng) * total;
        const auto t = std::size_t(std::lower_bound(cdf.begin(), cdf.end(), x) - cdf.begin());
        const auto& f = mesh.triangles[std::min(t, cdf.size() - 1)];
        double a = u01(rng), b = u01(rng);
        if (a + b > 1) { a = 1 - a; b = 1 - b; }
        const Vec3& p0 = mesh.vertices[f[0]];
        out.push_back(p0 + a * (mesh.vertices[f[1]] - p0) + b * (mesh.vertices[f[2]] - p0));
    }
    std::vector<char> used(mesh.vertices.size(), 0);
    for (const auto& f : mesh.triangles) used[f[0]] = used[f[1]] = used[f[2]] = 1;
    for (std::size_t v = 0; v < mesh.vertices.size(); ++v)
        if (used[v]) out.push_back(mesh.vertices[v]);
    return out;
}

/// Greedy set cover of the samples by @p n candidate balls grown by delta, with lazy gains.
/// visit(j, f) calls f(sample) for every sample within delta of candidate j (a grid query or
/// the cover lists). Adds to @p selected until every sample is covered or it
/// holds @p limit balls; returns whether everything was covered. @p covered is updated.
/// @p held, when given, counts the samples visit(j) reaches: the first gains when nothing is
/// covered yet, without visiting them. With @p give_up_early it returns false as soon as the
/// picks left cannot cover what is left (for callers that only ask whether it covers: the
/// partial selection is then not the greedy's).
template <class Visit>
bool greedy_cover(std::size_t n, Visit&& visit, std::size_t limit, std::vector<std::size_t>& selected,
                  std::vector<char>& covered, const std::function<std::size_t(std::size_t)>& held = {},
                  bool give_up_early = false) {
    std::size_t uncovered = std::size_t(std::count(covered.begin(), covered.end(), 0));
    if (uncovered == 0) return true;
    auto gain = [&](std::size_t j) {
        std::size_t g = 0;
        visit(j, [&](std::uint32_t i) { g += !covered[i]; });
        return g;
    };
    std::vector<std::size_t> g0(n);
    const bool none_covered = held && uncovered == covered.size();
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 64), [&](const auto& range) {
        for (std::size_t j = range.begin(); j != range.end(); ++j) g0[j] = none_covered ? held(j) : gain(j);
    });
    std::priority_queue<std::pair<std::size_t, std::size_t>> heap;  // (gain, n - index): ties to the lower index
    for (std::size_t j = 0; j < n; ++j)
        if (g0[j] > 0) heap.push({g0[j], n - j});
    while (uncovered > 0) {
        if (selected.size() >= limit || heap.empty()) return false;
        // Every gain in the heap is at least the candidate's gain now: when the picks left
        // cannot cover what is left even at the largest, the cover fails as it would have.
        if (give_up_early && heap.top().first * (limit - selected.size()) < uncovered) return false;
        const auto key = heap.top().second;
        heap.pop();
        const std::size_t j = n - key;
        const std::size_t now = gain(j);
        if (now == 0) continue;
        if (!heap.empty() && now < heap.top().first) {
            heap.push({now, key});
            continue;
        }
        selected.push_back(j);
        visit(j, [&](std::uint32_t i) {
            if (!covered[i]) {
                covered[i] = 1;
                --uncovered;
            }
        });
    }
    return true;
}

}  // namespace

Nearest nearest_balls(const std::vector<Vec3>& samples, const std::vector<Ball>& balls) {
    Nearest out;
    out.d.assign(samples.size(), 0.0);
    out.owner.assign(samples.size(), 0);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, samples.size(), 512), [&](const auto& range) {
        for (std::size_t i = range.begin(); i != range.end(); ++i) {
            double best = std::numeric_limits<double>::infinity();
            std::uint32_t arg = 0;
            for (std::size_t j = 0; j < balls.size(); ++j) {
                const double d = (samples[i] - balls[j].c).norm() - balls[j].r;
                if (d < best) {
                    best = d;
                    arg = std::uint32_t(j);
                }
            }
            out.d[i] = best;
            out.owner[i] = arg;
        }
    });
    return out;
}

namespace {

constexpr std::size_t kNear = 8;
using NearList = std::vector<std::array<std::uint32_t, kNear>>;

/// For each sample the kNear balls of smallest signed distance (brute force, parallel).
NearList near_lists(const std::vector<Vec3>& samples, const std::vector<Ball>& balls) {
    NearList out(samples.size());
    const std::size_t k = std::min(kNear, balls.size());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, samples.size(), 256), [&](const auto& range) {
        std::vector<std::pair<double, std::uint32_t>> d(balls.size());
        for (std::size_t i = range.begin(); i != range.end(); ++i) {
            for (std::size_t j = 0; j < balls.size(); ++j)
                d[j] = {(samples[i] - balls[j].c).norm() - balls[j].r, std::uint32_t(j)};
            std::partial_sort(d.begin(), d.begin() + std::ptrdiff_t(k), d.end());
            for (std::size_t m = 0; m < kNear; ++m) out[i][m] = d[std::min(m, k - 1)].second;
        }
    });
    return out;
}

/// nearest_balls restricted to each sample's list.
Nearest nearest_in_lists(const std::vector<Vec3>& samples, const std::vector<Ball>& balls, const NearList& lists) {
    Nearest out;
    out.d.assign(samples.size(), 0.0);
    out.owner.assign(samples.size(), 0);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, samples.size(), 1024), [&](const auto& range) {
        for (std::size_t i = range.begin(); i != range.end(); ++i) {
            double best = std::numeric_limits<double>::infinity();
            std::uint32_t arg = 0;
            for (std::uint32_t j : lists[i]) {
                const double d = (samples[i] - balls[j].c).norm() - balls[j].r;
                if (d < best) {
                    best = d;
                    arg = j;
                }
            }
            out.d[i] = best;
            out.owner[i] = arg;
        }
    });
    return out;
}

}  // namespace

/// Conservative fit: shrink each ball (largest first, twice over) to the farthest sample
/// only it holds with the margin, never below @p floor (its radius before growing): every
/// sample stays inside some ball by the margin. "Holds" allows a relative 1e-12 of rounding,
/// so the sample a ball was grown to reach counts as held.
void shrink_keeping_cover(std::vector<Ball>& balls, const std::vector<double>& floor,
                          const std::vector<Vec3>& samples, double margin) {
    const std::size_t n = balls.size();
    std::vector<std::vector<std::uint32_t>> holds(n);  // samples ball j holds with the margin
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 4), [&](const auto& range) {
        for (std::size_t j = range.begin(); j != range.end(); ++j)
            for (std::size_t i = 0; i < samples.size(); ++i)
                if ((samples[i] - balls[j].c).norm() + margin <= balls[j].r * (1 + 1e-12))
                    holds[j].push_back(std::uint32_t(i));
    });
    std::vector<std::uint32_t> count(samples.size(), 0);
    for (const auto& h : holds)
        for (std::uint32_t i : h) ++count[i];
    std::vector<std::size_t> order(n);
    std::iota(order.begin(), order.end(), std::size_t(0));
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return balls[a].r > balls[b].r; });
    for (int pass = 0; pass < 2; ++pass)
        for (std::size_t j : order) {
            double need = floor[j];
            for (std::uint32_t i : holds[j])
                if (count[i] == 1) need = std::max(need, (samples[i] - balls[j].c).norm() + margin);
            if (need >= balls[j].r) continue;
            balls[j].r = need;
            std::vector<std::uint32_t> kept;
            for (std::uint32_t i : holds[j]) {
                if ((samples[i] - balls[j].c).norm() + margin <= need * (1 + 1e-12)) kept.push_back(i);
                else --count[i];
            }
            holds[j] = std::move(kept);
        }
}

SphereSet to_sphere_set(const std::vector<Ball>& balls) {
    std::vector<Vec3> c;
    std::vector<double> r;
    for (const auto& b : balls) {
        c.push_back(b.c);
        r.push_back(b.r);
    }
    return make_sphere_set(c, r);
}

/// One round of refinement: every ball moves its surface towards its mesh samples (the
/// samples it is nearest to) and away from where its exposed surface leaves the mesh, by
/// a damped least-squares step weighted towards the largest errors (IRLS for a high
/// power of the error, which approximates the maximum).
std::vector<Ball> refine_step(const std::vector<Ball>& balls, const std::vector<Vec3>& samples, const Nearest& near,
                              const std::vector<Vec3>& union_samples, const std::vector<std::uint32_t>& union_owner,
                              const std::vector<double>& union_residual, double scale, double step_limit) {
    const std::size_t n = balls.size();
    std::vector<Eigen::Matrix4d> A(n, Eigen::Matrix4d::Zero());
    std::vector<Eigen::Vector4d> b(n, Eigen::Vector4d::Zero());
    auto add = [&](std::size_t j, const Vec3& x, double residual) {
        Vec3 u = x - balls[j].c;
        const double len = u.norm();
        if (len < 1e-12 * scale) return;
        u /= len;
        const double w = std::pow(std::abs(residual) / scale, 4.0) + 0.02;  // IRLS towards the maximum, anchored
        const Eigen::Vector4d a(u.x(), u.y(), u.z(), 1.0);
        A[j] += w * a * a.transpose();
        b[j] += w * residual * a;
    };
    for (std::size_t i = 0; i < samples.size(); ++i) add(near.owner[i], samples[i], near.d[i]);
    for (std::size_t q = 0; q < union_samples.size(); ++q) add(union_owner[q], union_samples[q], union_residual[q]);
    std::vector<Ball> out = balls;
    for (std::size_t j = 0; j < n; ++j) {
        const double damp = 1e-3 * (A[j].trace() + 1e-12);
        Eigen::Matrix4d M = A[j] + damp * Eigen::Matrix4d::Identity();
        const Eigen::Vector4d x = M.ldlt().solve(b[j]);
        // x moves the sphere surface at direction u by u.dc + dr, fitting the residuals.
        Eigen::Vector4d step = x;
        const double len = step.norm();
        if (len > step_limit) step *= step_limit / len;
        out[j].c += Vec3(step[0], step[1], step[2]);
        out[j].r = std::max(out[j].r + step[3], 1e-6 * scale);
    }
    return out;
}

}  // namespace detail

using namespace detail;

namespace {

/// The candidate balls: inscribed balls (radius the distance to the surface) at the given
/// centres that lie inside the mesh, thinned by a stride to at most max(6000, 4 @p count),
/// one per centre (duplicates would count towards the budget twice).
std::vector<detail::Ball> inscribed_candidates(const SphereSet& candidates, const MeshDistance& dist, double diag,
                                               std::size_t count) {
    std::vector<detail::Ball> cand;
    const std::size_t limit = std::max<std::size_t>(6000, 4 * count);
    const std::size_t stride = std::max<std::size_t>(1, (candidates.size() + limit - 1) / limit);
    std::vector<Vec3> centers;
    for (std::size_t i = 0; i < candidates.size(); i += stride)
        centers.push_back(candidates.centers.row(Eigen::Index(i)).transpose());
    std::vector<double> r(centers.size());
    std::vector<char> inside(centers.size());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, centers.size(), 64), [&](const auto& range) {
        for (std::size_t i = range.begin(); i != range.end(); ++i) {
            const double s = dist.signed_distance(centers[i]);
            inside[i] = s < 0;
            r[i] = -s;
        }
    });
    for (std::size_t i = 0; i < centers.size(); ++i)
        if (inside[i] && r[i] > 1e-9 * diag) cand.push_back({centers[i], r[i]});
    std::sort(cand.begin(), cand.end(), [](const detail::Ball& a, const detail::Ball& b) {
        return std::lexicographical_compare(a.c.data(), a.c.data() + 3, b.c.data(), b.c.data() + 3);
    });
    cand.erase(std::unique(cand.begin(), cand.end(),
                           [](const detail::Ball& a, const detail::Ball& b) { return a.c == b.c; }),
               cand.end());
    if (cand.empty()) throw Error("fit: no candidate sphere centre lies inside the source mesh");
    if (cand.size() < count)
        throw Error("fit: only " + std::to_string(cand.size()) + " candidate spheres for a count of " +
                    std::to_string(count) + " (convert at a finer resolution)");
    return cand;
}

/// Exactly @p count of the candidates @p cand (which may be thinned): the greedy set cover
/// of the @p samples at the smallest cover distance (bisected) that needs at most @p count
/// balls; the rest of the budget on what is left uncovered at smaller distances, and, when
/// still short (candidates with nothing left to cover), the candidates farthest from the
/// chosen centres. @p cover_distance receives the distance found.
std::vector<detail::Ball> select_by_cover(std::vector<detail::Ball> cand, const std::vector<Vec3>& samples,
                                          const detail::PointGrid& grid, std::size_t count, double diag,
                                          double& cover_distance, const Progress& progress) {
    using detail::greedy_cover;
    std::vector<char> covered(samples.size(), 0);
    std::vector<std::size_t> selected;
    double d_hi = diag / 256.0, d_lo = 0.0;
    auto bracket = [&] {
        for (;;) {
            selected.clear();
            std::fill(covered.begin(), covered.end(), 0);
            const auto in_grid = [&](std::size_t j, auto&& f) { grid.for_each_in_ball(cand[j].c, cand[j].r + d_hi, f); };
            const auto held = [&](std::size_t j) { return grid.count_in_ball(cand[j].c, cand[j].r + d_hi); };
            if (greedy_cover(cand.size(), in_grid, count, selected, covered, held, true)) return;
            d_lo = d_hi;
            d_hi *= 2.0;
            if (d_hi > 4 * diag) throw Error("fit: the candidates cannot cover the mesh surface");
        }
    };
    bracket();
    // Small counts need a large cover distance, where every candidate holds most samples:
    // thin the candidates so that the cover lists stay within about 30 million entries.
    {
        const std::size_t probe = std::min<std::size_t>(cand.size(), 128);
        double held = 0;
        for (std::size_t k = 0; k < probe; ++k) {
            const detail::Ball& b = cand[k * cand.size() / probe];
            held += double(grid.count_in_ball(b.c, b.r + d_hi));
        }
        const double estimate = held / double(probe) * double(cand.size());
        const auto keep = std::max<std::size_t>(4 * count, std::size_t(double(cand.size()) * 3e7 / estimate));
        if (estimate > 3e7 && keep < cand.size()) {
            std::vector<detail::Ball> thinned;
            for (std::size_t k = 0; k < keep; ++k) thinned.push_back(cand[k * cand.size() / keep]);
            cand = std::move(thinned);
            d_lo = 0.0;
            bracket();
        }
    }
    const detail::CoverLists lists(cand, grid, d_hi);
    std::vector<std::size_t> best = selected;
    for (int it = 0; it < 16; ++it) {
        const double mid = 0.5 * (d_lo + d_hi);
        selected.clear();
        std::fill(covered.begin(), covered.end(), 0);
        const auto in_lists = [&](std::size_t j, auto&& f) { lists.for_each(j, mid, f); };
        const auto held = [&](std::size_t j) { return lists.count(j, mid); };
        if (greedy_cover(cand.size(), in_lists, count, selected, covered, held, true)) {
            d_hi = mid;
            best = selected;
        } else {
            d_lo = mid;
        }
        progress.report("fit: select", 0.1 + 0.6 * double(it + 1) / 16.0);
    }
    // Spend the rest of the budget on what is not covered at smaller distances.
    selected = best;
    for (double d = d_lo; selected.size() < count && d > 1e-6 * diag; d *= 0.5) {
        std::fill(covered.begin(), covered.end(), 0);
        for (std::size_t j : selected) lists.for_each(j, d, [&](std::uint32_t i) { covered[i] = 1; });
        greedy_cover(cand.size(), [&](std::size_t j, auto&& f) { lists.for_each(j, d, f); }, count, selected,
                     covered);
    }
    // Rarely the budget is still not spent: add the candidates farthest from the chosen centres.
    if (selected.size() < count) {
        std::vector<double> gap(cand.size(), std::numeric_limits<double>::infinity());
        std::vector<char> chosen(cand.size(), 0);
        auto take = [&](std::size_t j) {
            chosen[j] = 1;
            for (std::size_t k = 0; k < cand.size(); ++k) gap[k] = std::min(gap[k], (cand[k].c - cand[j].c).norm());
        };
        for (std::size_t j : selected) take(j);
        while (selected.size() < count) {
            std::size_t far = 0;
            double most = -1;
            for (std::size_t k = 0; k < cand.size(); ++k)
                if (!chosen[k] && gap[k] > most) { most = gap[k]; far = k; }
            selected.push_back(far);
            take(far);
        }
    }
    cover_distance = d_hi;
    std::vector<detail::Ball> balls;
    for (std::size_t j : selected) balls.push_back(cand[j]);
    return balls;
}

/// The fit's error on a state: the largest two-sided sample error (mesh samples to the
/// balls, union-surface and crease samples to the mesh) plus twice the mean, since the
/// maximum leads and the mean keeps the rest of the surface (and the volume) from drifting.
/// Fills @p near (each mesh sample's ball, through @p lists) and the union samples @p us,
/// their spheres @p uo and their signed distances outside the mesh @p ur.
double fit_error(const std::vector<detail::Ball>& bs, const std::vector<Vec3>& samples, const detail::NearList& lists,
                 const MeshDistance& dist, double union_spacing, detail::Nearest& near, std::vector<Vec3>& us,
                 std::vector<std::uint32_t>& uo, std::vector<double>& ur) {
    near = detail::nearest_in_lists(samples, bs, lists);
    const SphereSet set = detail::to_sphere_set(bs);
    us = sample_union_surface(set, union_spacing, &uo);
    std::vector<std::array<std::uint32_t, 2>> pairs;
    const auto creases = sample_union_creases(set, 0.5 * union_spacing, &pairs);
    for (std::size_t k = 0; k < creases.size(); ++k) {
        us.push_back(creases[k]);
        uo.push_back(pairs[k][0]);
        us.push_back(creases[k]);
        uo.push_back(pairs[k][1]);
    }
    ur.assign(us.size(), 0.0);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, us.size(), 256), [&](const auto& range) {
        for (std::size_t q = range.begin(); q != range.end(); ++q) ur[q] = -dist.signed_distance(us[q]);
    });
    double worst_err = 0, sum = 0;
    for (double d : near.d) { worst_err = std::max(worst_err, std::abs(d)); sum += std::abs(d); }
    for (double d : ur) { worst_err = std::max(worst_err, std::abs(d)); sum += std::abs(d); }
    return worst_err + 2.0 * sum / double(near.d.size() + ur.size());
}

/// Refinement: up to @p iterations steps (detail::refine_step) from @p balls with a halving
/// step when a trial is worse, returning the best state by fit_error. Each mesh sample looks
/// at its nearest balls (the lists refreshed every 8 rounds).
std::vector<detail::Ball> refine(std::vector<detail::Ball> balls, const std::vector<Vec3>& samples,
                                 const MeshDistance& dist, double sample_spacing, double offset, double diag,
                                 int iterations, const Progress& progress) {
    const double union_spacing = 1.5 * sample_spacing;
    detail::NearList lists = detail::near_lists(samples, balls);
    detail::Nearest near;
    std::vector<Vec3> us;
    std::vector<std::uint32_t> uo;
    std::vector<double> ur;
    double err = fit_error(balls, samples, lists, dist, union_spacing, near, us, uo, ur);
    std::vector<detail::Ball> best_balls = balls;
    double best_err = err;
    double step = 0.5 * std::max(offset, sample_spacing);
    for (int it = 0; it < iterations; ++it) {
        if (it > 0 && it % 8 == 0) lists = detail::near_lists(samples, balls);
        auto trial = detail::refine_step(balls, samples, near, us, uo, ur, std::max(err, 1e-12 * diag), step);
        detail::Nearest tn;
        std::vector<Vec3> tus;
        std::vector<std::uint32_t> tuo;
        std::vector<double> tur;
        const double terr = fit_error(trial, samples, lists, dist, union_spacing, tn, tus, tuo, tur);
        if (terr < best_err) {
            best_err = terr;
            best_balls = trial;
        }
        if (terr <= err * 1.02) {
            balls = std::move(trial);
            near = std::move(tn);
            us = std::move(tus);
            uo = std::move(tuo);
            ur = std::move(tur);
            err = terr;
        } else {
            step *= 0.5;
            if (step < 0.02 * sample_spacing) break;  // converged
        }
        progress.report("fit: refine", double(it + 1) / double(iterations));
    }
    return best_balls;
}

}  // namespace

FitResult fit_spheres(const TriangleMesh& mesh, const SphereSet& candidates, const FitOptions& options,
                      const Progress& progress) {
    validate_mesh(mesh, "the fit's source mesh");
    validate_spheres(candidates, "the fit's candidate spheres");
    if (options.count == 0) throw Error("fit: the sphere count must be at least 1");
    // Inside and outside (the candidates' radii, the conservative growth) come from the
    // closest face's side, which means nothing for a mesh with a border.
    require_closed_mesh(mesh, "fit");
    Vec3 lo, hi;
    mesh_bounds(mesh, lo, hi);
    const double diag = (hi - lo).norm();
    if (!(diag > 0)) throw Error("fit: the source mesh is degenerate (zero extent)");
    const MeshDistance dist(mesh);

    std::vector<detail::Ball> cand = inscribed_candidates(candidates, dist, diag, options.count);
    const std::size_t nsamples =
        options.surface_samples ? options.surface_samples : std::clamp<std::size_t>(20000 + 60 * options.count, 20000, 120000);
    const auto samples = detail::sample_surface(mesh, nsamples);
    const double area = mesh_area(mesh);
    FitResult result;
    result.sample_spacing = std::sqrt(area / double(nsamples));
    const detail::PointGrid grid(samples, std::max(diag / 64.0, 2.0 * result.sample_spacing));
    // Parts of the whole: the selection, the refinement, the conservative pass.
    const Progress select = progress.slice(0.0, 0.3),
                   refining = progress.slice(0.3, options.conservative ? 0.7 : 1.0),
                   conservative = progress.slice(0.7, 1.0);
    select.report("fit: select", 0.0);
    std::vector<detail::Ball> balls =
        select_by_cover(std::move(cand), samples, grid, options.count, diag, result.cover_distance, select);
    select.report("fit: select", 1.0);

    // Balanced: every ball grows by half the largest distance of a sample outside them.
    const detail::Nearest near = detail::nearest_balls(samples, balls);
    const double worst = *std::max_element(near.d.begin(), near.d.end());
    result.offset = 0.5 * std::max(0.0, worst);
    for (auto& b : balls) b.r += result.offset;

    if (options.refine_iterations > 0)
        balls = refine(std::move(balls), samples, dist, result.sample_spacing, result.offset, diag,
                       options.refine_iterations, refining);
    if (options.conservative) {
        const auto fit = detail::conservative_fit(mesh, dist, std::move(balls), result.sample_spacing, diag, conservative);
        balls = fit.balls;
        result.worst_gap = fit.worst_gap;
        result.worst_protrusion = fit.worst_protrusion;
        result.cover_certified = fit.certified;
    } else {
        // Sampled figures (no bound): the fit's samples outside, its union's surface outside.
        for (double d : detail::nearest_balls(samples, balls).d) result.worst_gap = std::max(result.worst_gap, d);
        std::vector<Vec3> us;
        std::vector<std::uint32_t> uo;
        std::vector<double> ur;
        detail::protrusion(balls, dist, 1.5 * result.sample_spacing, us, uo, ur, &result.worst_protrusion);
    }
    result.spheres = detail::to_sphere_set(balls);
    progress.report(options.conservative ? "fit: conservative" : "fit: refine", 1.0);
    if (options.measure) result.distance = union_mesh_distance(result.spheres, mesh, diag / 500.0);
    return result;
}

}  // namespace uos
