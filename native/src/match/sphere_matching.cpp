// Matching the spheres of two models (thesis 6.3): frames, the normalised sphere distance,
// the exact optimal matching and the rule for the spheres left over.
//
// Exactness without n x k feature distances. Every pair's cost is bounded below by the
// squared distance between 8-vectors E = (sqrt(wp/4) c, sqrt(ws/0.25) r, sqrt(wf/16) sorted
// arm lengths): position and size terms are exactly that, and the feature distance is at
// least the sorted-length distance (feature_distance_bound). So:
//  1. candidates: each row's nearest columns and each column's nearest rows under that
//     bound get their exact cost;
//  2. solve the sparse assignment (assignment.h), which also gives duals u, v;
//  3. certify: the sparse optimum is optimal for the full n x k problem iff every pair has
//     cost >= u_i + v_j. Pairs whose bound already says so are skipped; the others get
//     their exact cost and, when they violate it, join the graph and we solve again.
// The loop ends with a certificate over all pairs, so the result is the exact optimum of
// the dense problem; in practice one or two rounds, with exact feature distances for a
// few dozen pairs per sphere.
#include "uos/match/sphere_matching.h"

#include <CGAL/Min_sphere_of_spheres_d.h>
#include <CGAL/Min_sphere_of_spheres_d_traits_3.h>
#include <CGAL/Simple_cartesian.h>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>
#include <tuple>

#include "uos/match/internal/assignment.h"
#include "uos/core/error.h"
#include "uos/match/sphere_parts.h"
#include "uos/match/internal/transform_fit.h"
#include "uos/measure/union_measures.h"

namespace uos {
namespace {

// Theoretical maxima of the three terms after normalisation (thesis 6.4.2).
constexpr double kPositionMax = 4.0;
constexpr double kSizeMax = 0.25;
constexpr double kFeatureMax = 16.0;

constexpr int kEmbed = 8;
using Embedding = std::array<double, kEmbed>;

void check_weights(const MatchWeights& w) {
    for (const double x : {w.position, w.size, w.feature})
        if (!(x >= 0.0 && x <= 1.0))
            throw Error("match: weights must be in [0, 1] (got " + std::to_string(w.position) + ", " +
                        std::to_string(w.size) + ", " + std::to_string(w.feature) + ")");
    if (w.position + w.size + w.feature <= 0.0) throw Error("match: at least one weight must be above 0");
}

Eigen::Matrix4d similarity(const Eigen::Matrix3d& linear, const Vec3& offset) {
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    m.topLeftCorner<3, 3>() = linear;
    m.topRightCorner<3, 1>() = offset;
    return m;
}

/// World -> normalised frame: x' = axes^T (x - centroid) / diameter.
Eigen::Matrix4d normalising_frame(const MatchModel& m, const Eigen::Matrix3d& axes) {
    const Eigen::Matrix3d l = axes.transpose() / m.diameter;
    return similarity(l, -l * m.centroid);
}

/// The two models in one frame and how to price a pair.
struct Problem {
    const SphereSet* a = nullptr;  ///< normalised
    const SphereSet* b = nullptr;
    const MatchModel* ma = nullptr;
    const MatchModel* mb = nullptr;
    MatchWeights w;
    bool b_rows = false;                 ///< rows are B's spheres (B is the smaller model)
    std::vector<std::uint8_t> part_pair;  ///< part_count_a x part_count_b, 1 = parts matched
    double part_penalty = 0.0;
    std::vector<Embedding> ea, eb;

    std::uint32_t rows() const { return std::uint32_t(b_rows ? b->size() : a->size()); }
    std::uint32_t cols() const { return std::uint32_t(b_rows ? a->size() : b->size()); }
    std::uint32_t a_of(std::uint32_t r, std::uint32_t c) const { return b_rows ? c : r; }
    std::uint32_t b_of(std::uint32_t r, std::uint32_t c) const { return b_rows ? r : c; }

    double penalty(std::uint32_t i, std::uint32_t j) const {
        if (part_pair.empty()) return 0.0;
        return part_pair[std::size_t(ma->part[i]) * mb->part_count + mb->part[j]] ? 0.0 : part_penalty;
    }
    /// Cost of A's sphere i with B's sphere j.
    double cost(std::uint32_t i, std::uint32_t j) const {
        const double dp = (a->centers.row(i) - b->centers.row(j)).squaredNorm();
        const double dr = a->radii[i] - b->radii[j];
        double c = w.position * dp / kPositionMax + w.size * dr * dr / kSizeMax + penalty(i, j);
        if (w.feature > 0) c += w.feature * feature_distance(ma->features[i], mb->features[j]) / kFeatureMax;
        return c;
    }
    /// cost(i, j) and true when it is below @p limit, else a value >= limit (a lower
    /// bound of it) and false.
    std::pair<double, bool> cost_below(std::uint32_t i, std::uint32_t j, double limit) const {
        const double dp = (a->centers.row(i) - b->centers.row(j)).squaredNorm();
        const double dr = a->radii[i] - b->radii[j];
        const double base = w.position * dp / kPositionMax + w.size * dr * dr / kSizeMax + penalty(i, j);
        if (base >= limit) return {base, false};
        if (w.feature <= 0) return {base, true};
        const double give_up = (limit - base) * kFeatureMax / w.feature;
        const double f = feature_distance_below(ma->features[i], mb->features[j], give_up);
        return {base + w.feature * f / kFeatureMax, f < give_up};
    }
    double bound(std::uint32_t i, std::uint32_t j) const {
        const Embedding& x = ea[i];
        const Embedding& y = eb[j];
        double s = 0.0;
        for (int k = 0; k < kEmbed; ++k) s += (x[std::size_t(k)] - y[std::size_t(k)]) * (x[std::size_t(k)] - y[std::size_t(k)]);
        return s;
    }
    double row_col_cost(std::uint32_t r, std::uint32_t c) const { return cost(a_of(r, c), b_of(r, c)); }
    double row_col_bound(std::uint32_t r, std::uint32_t c) const { return bound(a_of(r, c), b_of(r, c)); }
    std::pair<double, bool> row_col_cost_below(std::uint32_t r, std::uint32_t c, double limit) const {
        return cost_below(a_of(r, c), b_of(r, c), limit);
    }
};

std::vector<Embedding> embed(const SphereSet& s, const std::vector<SphereFeature>& f, const MatchWeights& w) {
    const double sp = std::sqrt(w.position / kPositionMax), sr = std::sqrt(w.size / kSizeMax),
                 sf = std::sqrt(w.feature / kFeatureMax);
    std::vector<Embedding> e(s.size());
    for (std::size_t i = 0; i < s.size(); ++i) {
        std::array<double, kFeatureArms> len = f[i].length;
        std::sort(len.begin(), len.end());
        for (int k = 0; k < 3; ++k) e[i][std::size_t(k)] = sp * s.centers(Eigen::Index(i), k);
        e[i][3] = sr * s.radii[Eigen::Index(i)];
        for (int k = 0; k < kFeatureArms; ++k) e[i][std::size_t(4 + k)] = sf * len[std::size_t(k)];
    }
    return e;
}

/// The @p count columns nearest row @p r under the bound (or rows nearest column).
template <class Dist>
void nearest(std::uint32_t n, std::size_t count, const Dist& dist, std::vector<std::uint32_t>& out) {
    std::vector<std::pair<double, std::uint32_t>> d(n);
    for (std::uint32_t j = 0; j < n; ++j) d[j] = {dist(j), j};
    count = std::min<std::size_t>(count, n);
    std::nth_element(d.begin(), d.begin() + std::ptrdiff_t(count) - (count > 0 ? 1 : 0), d.end());
    out.clear();
    for (std::size_t k = 0; k < count; ++k) out.push_back(d[k].second);
}

/// Largest number of sphere pairs matched (the exact costs are cached densely).
constexpr std::size_t kMaxPairs = std::size_t(64) << 20;

/// Exact minimum-cost matching of every row; returns the column of each row.
std::vector<std::int32_t> optimal_matching(const Problem& p, const Progress& progress, MatchCandidates* carry) {
    const std::uint32_t rows = p.rows(), cols = p.cols();
    const std::size_t pairs = std::size_t(rows) * cols;
    if (pairs > kMaxPairs)
        throw Error("match: " + std::to_string(rows) + " x " + std::to_string(cols) +
                    " spheres is too many pairs (at most 64 million, e.g. 8000 x 8000): simplify the models first");
    constexpr std::size_t kRowCandidates = 16, kColCandidates = 4, kMaxAdded = 32;
    const double nan = std::numeric_limits<double>::quiet_NaN();
    std::vector<double> exact(pairs, nan);      // cached exact costs
    std::vector<float> lower(pairs, 0.0f);      // cached lower bounds of the others
    std::vector<std::uint8_t> in_graph(pairs, 0);
    std::vector<std::vector<std::uint32_t>> graph(rows);  // each row's columns in the graph
    auto at = [cols](std::uint32_t r, std::uint32_t c) { return std::size_t(r) * cols + c; };
    auto price = [&](std::uint32_t r, std::uint32_t c) {
        double& x = exact[at(r, c)];
        if (std::isnan(x)) x = p.row_col_cost(r, c);
        return x;
    };
    auto join = [&](std::uint32_t r, std::uint32_t c) {
        if (!in_graph[at(r, c)]) {
            in_graph[at(r, c)] = 1;
            graph[r].push_back(c);
        }
    };
    // Candidates: nearest columns of each row, nearest rows of each column, and a greedy
    // matching under the bound (so that the graph has an assignment).
    std::vector<std::vector<std::uint32_t>> near_cols(rows), near_rows(cols);
    tbb::parallel_for(tbb::blocked_range<std::uint32_t>(0, rows, 64), [&](const auto& range) {
        for (std::uint32_t r = range.begin(); r != range.end(); ++r)
            nearest(cols, kRowCandidates, [&](std::uint32_t c) { return p.row_col_bound(r, c); }, near_cols[r]);
    });
    tbb::parallel_for(tbb::blocked_range<std::uint32_t>(0, cols, 64), [&](const auto& range) {
        for (std::uint32_t c = range.begin(); c != range.end(); ++c)
            nearest(rows, kColCandidates, [&](std::uint32_t r) { return p.row_col_bound(r, c); }, near_rows[c]);
    });
    for (std::uint32_t r = 0; r < rows; ++r)
        for (const std::uint32_t c : near_cols[r]) join(r, c);
    for (std::uint32_t c = 0; c < cols; ++c)
        for (const std::uint32_t r : near_rows[c]) join(r, c);
    // The graph a previous matching of these models ended with (a registration's last
    // round): after a small move it holds most of the pairs this one needs.
    if (carry)
        for (const auto& [ia, ib] : carry->pairs) {
            const std::uint32_t r = p.b_rows ? ib : ia, c = p.b_rows ? ia : ib;
            if (r < rows && c < cols) join(r, c);
        }
    {
        std::vector<std::uint8_t> taken(cols, 0);
        for (std::uint32_t r = 0; r < rows; ++r) {
            double best = std::numeric_limits<double>::infinity();
            std::uint32_t pick = 0;
            for (std::uint32_t c = 0; c < cols; ++c)
                if (!taken[c]) {
                    const double d = p.row_col_bound(r, c);
                    if (d < best) best = d, pick = c;
                }
            taken[pick] = 1;
            join(r, pick);
        }
    }
    tbb::parallel_for(tbb::blocked_range<std::uint32_t>(0, rows, 16), [&](const auto& range) {
        for (std::uint32_t r = range.begin(); r != range.end(); ++r)
            for (const std::uint32_t c : graph[r]) price(r, c);
    });
    // Rows < columns: zero-cost dummy rows joined to every column make the problem square
    // (they take the columns left over), so every round can start from the last one.
    const std::uint32_t dummies = cols - rows;
    const bool square = std::size_t(dummies) * cols <= (std::size_t(4) << 20);

    Assignment sol;
    // A carried solution of the same shape starts the first round on a dense carried graph
    // (see MatchCandidates::warm_above). Its edges are all in the graph.
    if (carry && carry->solution.ok() && carry->pairs.size() > carry->warm_above * rows &&
        carry->solution.col_of_row.size() == (square ? cols : rows) && carry->solution.row_of_col.size() == cols &&
        carry->b_rows == p.b_rows) {
        sol = carry->solution;
        // The costs moved: give each row the largest dual its edges allow under the carried
        // column duals (the solver only lowers them), so that it keeps its assignment where
        // that is still its cheapest edge.
        for (std::uint32_t r = 0; r < rows; ++r) {
            double low = std::numeric_limits<double>::infinity();
            for (const std::uint32_t c : graph[r]) low = std::min(low, exact[at(r, c)] - sol.col_dual[c]);
            sol.row_dual[r] = low;
        }
        if (square && dummies > 0) {
            double low = std::numeric_limits<double>::infinity();
            for (std::uint32_t c = 0; c < cols; ++c) low = std::min(low, -sol.col_dual[c]);
            for (std::uint32_t d = 0; d < dummies; ++d) sol.row_dual[rows + d] = low;
        }
    }
    std::vector<std::size_t> want(rows, kRowCandidates);
    for (int round = 0;; ++round) {
        if (round > 500) throw Error("match: the optimal matching did not settle (internal error)");
        progress.report("match", std::min(0.9, 0.1 + 0.05 * round));
        std::vector<AssignmentEdge> edges;
        for (std::uint32_t r = 0; r < rows; ++r)
            for (const std::uint32_t c : graph[r]) edges.push_back({r, c, exact[at(r, c)]});
        if (square)
            for (std::uint32_t d = 0; d < dummies; ++d)
                for (std::uint32_t c = 0; c < cols; ++c) edges.push_back({rows + d, c, 0.0});
        const bool warm = sol.ok() && !sol.col_of_row.empty();
        sol = solve_assignment(square ? cols : rows, cols, edges, warm ? &sol : nullptr);
        if (!sol.ok()) {
            // Too few candidate columns for these rows: give them more.
            std::vector<std::uint32_t> stuck;
            for (const std::uint32_t r : sol.stuck_rows)
                if (r < rows) stuck.push_back(r);
            tbb::parallel_for(tbb::blocked_range<std::size_t>(0, stuck.size(), 4), [&](const auto& range) {
                std::vector<std::uint32_t> more;
                for (std::size_t k = range.begin(); k != range.end(); ++k) {
                    const std::uint32_t r = stuck[k];
                    want[r] = std::min<std::size_t>(cols, want[r] * 2);
                    nearest(cols, want[r], [&](std::uint32_t c) { return p.row_col_bound(r, c); }, more);
                    near_cols[r] = more;
                }
            });
            for (const std::uint32_t r : stuck)
                for (const std::uint32_t c : near_cols[r]) {
                    join(r, c);
                    price(r, c);
                }
            sol = Assignment();
            continue;
        }
        // Certificate over every pair: cost(r, c) >= u_r + v_c. Pairs the bound cannot
        // clear are priced most promising first (lowest bound on the reduced cost); a row
        // stops at kMaxAdded violations (it is checked again next round), so only a round
        // without any certifies.
        std::vector<std::vector<std::uint32_t>> add(rows);
        tbb::parallel_for(tbb::blocked_range<std::uint32_t>(0, rows, 16), [&](const auto& range) {
            std::vector<std::pair<double, std::uint32_t>> open;
            for (std::uint32_t r = range.begin(); r != range.end(); ++r) {
                const double u = sol.row_dual[r];
                const double tol = 1e-12 + 1e-9 * std::abs(u);
                open.clear();
                for (std::uint32_t c = 0; c < cols; ++c) {
                    const std::size_t k = at(r, c);
                    if (in_graph[k]) continue;
                    const double limit = u + sol.col_dual[c] - tol;
                    if (!std::isnan(exact[k])) {
                        if (exact[k] < limit) add[r].push_back(c);
                        continue;
                    }
                    if (double(lower[k]) >= limit) continue;
                    const double b = p.row_col_bound(r, c);
                    if (b < limit) open.emplace_back(b - sol.col_dual[c], c);
                }
                // The most promising few in order, the rest as they come.
                const std::size_t head = std::min(open.size(), 4 * kMaxAdded);
                std::partial_sort(open.begin(), open.begin() + std::ptrdiff_t(head), open.end());
                for (const auto& [lb, c] : open) {
                    if (add[r].size() >= kMaxAdded) break;
                    const double limit = u + sol.col_dual[c] - tol;
                    const auto [x, below] = p.row_col_cost_below(r, c, limit);
                    if (below) {
                        exact[at(r, c)] = x;
                        if (x < limit) add[r].push_back(c);
                    } else {
                        lower[at(r, c)] = float(x * (1.0 - 1e-6));  // rounded down: still a bound
                    }
                }
            }
        });
        bool changed = false;
        for (std::uint32_t r = 0; r < rows; ++r)
            for (const std::uint32_t c : add[r]) {
                join(r, c);
                changed = true;
            }
        if (!changed) {
            if (carry) {
                carry->pairs.clear();
                for (std::uint32_t r = 0; r < rows; ++r)
                    for (const std::uint32_t c : graph[r]) carry->pairs.push_back({p.a_of(r, c), p.b_of(r, c)});
                carry->solution = sol;
                carry->b_rows = p.b_rows;
            }
            sol.col_of_row.resize(rows);
            return sol.col_of_row;
        }
    }
}

/// Parts of A matched to parts of B (thesis 6.3.2 (b)), by the same distance on each part's
/// volume-weighted centre and equivalent radius, and the same rule for left-over parts.
std::vector<std::uint8_t> match_parts(const SphereSet& a, const SphereSet& b, const MatchModel& ma,
                                      const MatchModel& mb, const MatchWeights& w) {
    auto describe = [](const SphereSet& s, const MatchModel& m) {
        std::vector<Vec3> c(m.part_count, Vec3::Zero());
        std::vector<double> v(m.part_count, 0.0);
        for (std::size_t i = 0; i < s.size(); ++i) {
            const double r = s.radii[Eigen::Index(i)], vol = r * r * r;
            c[m.part[i]] += vol * s.centers.row(Eigen::Index(i)).transpose();
            v[m.part[i]] += vol;
        }
        std::vector<std::pair<Vec3, double>> out(m.part_count);
        for (std::uint32_t k = 0; k < m.part_count; ++k)
            out[k] = {v[k] > 0 ? Vec3(c[k] / v[k]) : Vec3::Zero(), std::cbrt(v[k])};
        return out;
    };
    const auto pa = describe(a, ma), pb = describe(b, mb);
    const bool b_rows = pb.size() < pa.size();
    const auto& rows = b_rows ? pb : pa;
    const auto& cols = b_rows ? pa : pb;
    const double wp = std::max(w.position, 1e-3), ws = std::max(w.size, 1e-3);
    auto pcost = [&](std::size_t r, std::size_t c) {
        const double dr = rows[r].second - cols[c].second;
        return wp * (rows[r].first - cols[c].first).squaredNorm() / kPositionMax + ws * dr * dr / kSizeMax;
    };
    std::vector<AssignmentEdge> edges;
    for (std::size_t r = 0; r < rows.size(); ++r)
        for (std::size_t c = 0; c < cols.size(); ++c) edges.push_back({std::uint32_t(r), std::uint32_t(c), pcost(r, c)});
    const Assignment sol = solve_assignment(std::uint32_t(rows.size()), std::uint32_t(cols.size()), edges);
    std::vector<std::uint8_t> pair(std::size_t(ma.part_count) * mb.part_count, 0);
    auto mark = [&](std::size_t r, std::size_t c) {
        const std::size_t ia = b_rows ? c : r, ib = b_rows ? r : c;
        pair[ia * mb.part_count + ib] = 1;
    };
    for (std::size_t r = 0; r < rows.size(); ++r) mark(r, std::size_t(sol.col_of_row[r]));
    for (std::size_t c = 0; c < cols.size(); ++c) {
        if (sol.row_of_col[c] >= 0) continue;
        std::size_t best = c;
        double bd = std::numeric_limits<double>::infinity();
        for (std::size_t o = 0; o < cols.size(); ++o)
            if (sol.row_of_col[o] >= 0) {
                const double d = (cols[o].first - cols[c].first).squaredNorm();
                if (d < bd) bd = d, best = o;
            }
        mark(std::size_t(sol.row_of_col[best]), c);
    }
    return pair;
}

/// Match normalised sets; fills pairs, costs, rotations (relative to @p prior), sums.
SphereMatch match_normalised(const SphereSet& an, const SphereSet& bn, const MatchModel& ma, const MatchModel& mb,
                             const MatchOptions& options, const Eigen::Matrix3d& prior, const Progress& progress,
                             MatchCandidates* carry = nullptr) {
    Problem p;
    p.a = &an;
    p.b = &bn;
    p.ma = &ma;
    p.mb = &mb;
    p.w = options.weights;
    p.b_rows = bn.size() < an.size();
    if (options.segmentation) {
        if (ma.part.size() != an.size() || mb.part.size() != bn.size())
            throw Error("match: segmentation asked for but a model has no parts");
        p.part_pair = match_parts(an, bn, ma, mb, options.weights);
        p.part_penalty = options.part_penalty;
    }
    p.ea = embed(an, ma.features, p.w);
    p.eb = embed(bn, mb.features, p.w);
    const std::vector<std::int32_t> col_of_row = optimal_matching(p, progress, carry);
    const std::uint32_t rows = p.rows(), cols = p.cols();
    const SphereSet& colset = p.b_rows ? an : bn;

    SphereMatch m;
    m.pairs.reserve(cols);
    std::vector<std::int32_t> row_of_col(cols, -1);
    for (std::uint32_t r = 0; r < rows; ++r) {
        const std::uint32_t c = std::uint32_t(col_of_row[r]);
        row_of_col[c] = std::int32_t(r);
        m.pairs.push_back({p.a_of(r, c), p.b_of(r, c)});
    }
    m.optimal_pairs = rows;
    // Left-overs: the partner of the nearest matched sphere of the same model.
    std::vector<std::uint32_t> matched;
    for (std::uint32_t c = 0; c < cols; ++c)
        if (row_of_col[c] >= 0) matched.push_back(c);
    std::vector<std::uint32_t> left;
    for (std::uint32_t c = 0; c < cols; ++c)
        if (row_of_col[c] < 0) left.push_back(c);
    std::vector<std::uint32_t> partner(left.size());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, left.size(), 32), [&](const auto& range) {
        for (std::size_t k = range.begin(); k != range.end(); ++k) {
            const auto c = colset.centers.row(left[k]);
            double bd = std::numeric_limits<double>::infinity();
            std::uint32_t best = matched.front();
            for (const std::uint32_t o : matched) {
                const double d = (colset.centers.row(o) - c).squaredNorm();
                if (d < bd) bd = d, best = o;
            }
            partner[k] = std::uint32_t(row_of_col[best]);
        }
    });
    for (std::size_t k = 0; k < left.size(); ++k) m.pairs.push_back({p.a_of(partner[k], left[k]), p.b_of(partner[k], left[k])});

    m.cost.resize(m.pairs.size());
    m.rotation.resize(m.pairs.size());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, m.pairs.size(), 64), [&](const auto& range) {
        for (std::size_t k = range.begin(); k != range.end(); ++k) {
            const auto [i, j] = m.pairs[k];
            m.cost[k] = p.cost(i, j) - p.penalty(i, j);  // the penalty only guides the matching
            Eigen::Matrix3d rot;
            feature_distance(ma.features[i], mb.features[j], &rot, &prior);
            m.rotation[k] = Eigen::Quaterniond(rot).normalized();
        }
    });
    m.optimal_cost = std::accumulate(m.cost.begin(), m.cost.begin() + std::ptrdiff_t(m.optimal_pairs), 0.0);
    m.shape_distance = std::accumulate(m.cost.begin(), m.cost.end(), 0.0) / double(m.cost.size());
    return m;
}

/// Chamfer distance between two normalised sets on (centre, radius), symmetric, on at
/// most @p limit spheres of each (every k-th).
double chamfer(const SphereSet& a, const SphereSet& b, std::size_t limit) {
    auto sample = [limit](const SphereSet& s) {
        const std::size_t step = (s.size() + limit - 1) / limit;
        std::vector<Eigen::Vector4d> out;
        for (std::size_t i = 0; i < s.size(); i += step)
            out.emplace_back(s.centers(Eigen::Index(i), 0), s.centers(Eigen::Index(i), 1),
                             s.centers(Eigen::Index(i), 2), s.radii[Eigen::Index(i)]);
        return out;
    };
    const auto sa = sample(a), sb = sample(b);
    auto one_way = [](const std::vector<Eigen::Vector4d>& x, const std::vector<Eigen::Vector4d>& y) {
        std::vector<double> d(x.size());
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, x.size(), 64), [&](const auto& range) {
            for (std::size_t i = range.begin(); i != range.end(); ++i) {
                double best = std::numeric_limits<double>::infinity();
                for (const auto& q : y) best = std::min(best, (x[i] - q).squaredNorm());
                d[i] = best;
            }
        });
        return std::accumulate(d.begin(), d.end(), 0.0) / double(std::max<std::size_t>(1, d.size()));
    };
    return one_way(sa, sb) + one_way(sb, sa);
}

bool same_pairs(const SphereMatch& x, const SphereMatch& y) { return x.pairs == y.pairs; }

}  // namespace

MatchModel prepare_match_model(const SphereSet& spheres, bool with_parts) {
    validate_spheres(spheres, "match");
    if (spheres.empty()) throw Error("match: a model has no spheres");
    if (spheres.size() >= std::numeric_limits<std::int32_t>::max()) throw Error("match: too many spheres");
    MatchModel m;
    m.spheres = spheres;
    m.features = sphere_features(spheres);
    const UnionMeasures u = measure_union(spheres);
    m.centroid = u.volume > 0 ? u.centroid : Vec3(spheres.centers.colwise().mean().transpose());
    // Axes: x the axis of largest inertia, z of least (thesis 6.3.1), right-handed.
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(u.inertia);
    m.axes.col(0) = eig.eigenvectors().col(2);
    m.axes.col(1) = eig.eigenvectors().col(1);
    m.axes.col(2) = eig.eigenvectors().col(0);
    if (m.axes.determinant() < 0) m.axes.col(2) *= -1.0;
    m.moments = Eigen::Vector3d(eig.eigenvalues()(2), eig.eigenvalues()(1), eig.eigenvalues()(0));
    using Traits = CGAL::Min_sphere_of_spheres_d_traits_3<CGAL::Simple_cartesian<double>, double>;
    std::vector<Traits::Sphere> balls;
    balls.reserve(spheres.size());
    for (std::size_t i = 0; i < spheres.size(); ++i) {
        const auto c = spheres.centers.row(Eigen::Index(i));
        balls.emplace_back(Traits::Point(c(0), c(1), c(2)), spheres.radii[Eigen::Index(i)]);
    }
    CGAL::Min_sphere_of_spheres_d<Traits> ms(balls.begin(), balls.end());
    m.diameter = 2.0 * ms.radius();
    if (!(m.diameter > 0)) throw Error("match: a model has zero size");
    if (with_parts) {
        const SphereParts parts = segment_spheres(spheres);
        m.part = parts.part;
        m.part_count = parts.count;
    }
    return m;
}

SphereMatch match_models(const MatchModel& a, const MatchModel& b, const MatchOptions& options, const Progress& progress) {
    check_weights(options.weights);
    if (options.iterations < 0) throw Error("match: iterations must be >= 0");
    progress.report("match", 0.0);
    const Eigen::Matrix4d fb = normalising_frame(b, options.alignment == Alignment::Moments ? b.axes : Eigen::Matrix3d::Identity());
    const SphereSet bn = transform_spheres(b.spheres, fb);
    Eigen::Matrix4d fa = normalising_frame(a, Eigen::Matrix3d::Identity());
    if (options.alignment == Alignment::Moments) {
        // The four proper rotations taking A's principal axes onto B's; keep the one
        // whose spheres lie closest.
        // Near-equal principal moments leave the turn about the third axis open.
        auto close = [](const Eigen::Vector3d& mo, int i, int j) {
            return std::abs(mo[i] - mo[j]) <= 0.05 * std::max(mo[i], mo[j]);
        };
        std::vector<Eigen::Matrix3d> turns{Eigen::Matrix3d::Identity()};
        for (const auto& [i, j, axis] : {std::tuple{0, 1, 2}, std::tuple{1, 2, 0}})
            if (close(a.moments, i, j) || close(b.moments, i, j))
                for (int step = 1; step < 36; ++step)
                    turns.push_back(Eigen::AngleAxisd(step * M_PI / 18, Vec3::Unit(axis)).toRotationMatrix());
        // Many candidates (turns) are told apart on fewer spheres.
        const std::size_t limit = turns.size() > 1 ? 400 : 1500;
        double best = std::numeric_limits<double>::infinity();
        for (const Eigen::Matrix3d& turn : turns)
            for (const Vec3& s : {Vec3(1, 1, 1), Vec3(1, -1, -1), Vec3(-1, 1, -1), Vec3(-1, -1, 1)}) {
                const Eigen::Matrix4d f = normalising_frame(a, a.axes * s.asDiagonal() * turn);
                const double d = chamfer(transform_spheres(a.spheres, f), bn, limit);
                if (d < best) best = d, fa = f;
            }
    }
    SphereSet an = transform_spheres(a.spheres, fa);
    Eigen::Matrix4d fit = Eigen::Matrix4d::Identity();  // rigid refinement in the normalised frame
    auto alignment = [&]() {
        Eigen::Matrix4d t = fb.inverse() * fit * fa;
        t.row(3) << 0, 0, 0, 1;
        return t;
    };
    // The first matching takes the first half; each refinement round an equal part of the rest.
    SphereMatch m = match_normalised(an, bn, a, b, options, rotation_part(alignment()),
                                     progress.slice(0.0, options.iterations > 0 ? 0.5 : 1.0));
    m.alignment = alignment();
    const Progress rounds = progress.slice(0.5, 1.0);
    for (int it = 0; it < options.iterations; ++it) {
        PointArray src(Eigen::Index(m.optimal_pairs), 3), dst(Eigen::Index(m.optimal_pairs), 3);
        const SphereSet cur = transform_spheres(an, fit);
        for (std::size_t k = 0; k < m.optimal_pairs; ++k) {
            src.row(Eigen::Index(k)) = cur.centers.row(m.pairs[k][0]);
            dst.row(Eigen::Index(k)) = bn.centers.row(m.pairs[k][1]);
        }
        const Eigen::Matrix4d step = fit_transform(src, dst, Eigen::VectorXd::Ones(src.rows()), TransformKind::Rigid);
        const Eigen::Matrix4d next = step * fit;
        const Eigen::Matrix4d keep = fit;
        fit = next;
        SphereMatch m2 = match_normalised(transform_spheres(an, fit), bn, a, b, options, rotation_part(alignment()),
                                          rounds.part(std::size_t(it), std::size_t(options.iterations)));
        m2.alignment = alignment();
        m2.iterations = it + 1;
        if (!(m2.shape_distance < m.shape_distance)) {
            fit = keep;
            break;
        }
        const bool settled = same_pairs(m, m2);
        m = std::move(m2);
        if (settled) break;
    }
    progress.report("match", 1.0);
    return m;
}

SphereMatch match_spheres(const SphereSet& a, const SphereSet& b, const MatchOptions& options, const Progress& progress) {
    check_weights(options.weights);
    auto prepare = [&](const SphereSet& s, const char* name) {
        try {
            return prepare_match_model(s, options.segmentation);
        } catch (const Cancelled&) {
            throw;
        } catch (const Error& e) {
            throw Error(std::string(name) + ": " + e.what());
        }
    };
    return match_models(prepare(a, "A"), prepare(b, "B"), options, progress);
}

SphereMatch match_models_in_frame(const MatchModel& a, const MatchModel& b, const Eigen::Matrix4d& a_to_b,
                                  const MatchOptions& options, MatchCandidates* candidates) {
    check_weights(options.weights);
    const Eigen::Matrix4d fb = normalising_frame(b, Eigen::Matrix3d::Identity());
    const SphereSet bn = transform_spheres(b.spheres, fb);
    const SphereSet an = transform_spheres(a.spheres, Eigen::Matrix4d(fb * a_to_b));
    SphereMatch m = match_normalised(an, bn, a, b, options, rotation_part(a_to_b), Progress(), candidates);
    m.alignment = a_to_b;
    return m;
}

}  // namespace uos
