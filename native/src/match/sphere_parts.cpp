// Segmentation of a sphere set into parts along its skeleton (thesis 6.3.2), with a
// normalized-cut refinement of the branching parts for 3D.
//
// 1. Skeleton (thesis). The edges of the regular triangulation (power_neighbours) between
//    spheres that intersect (|c1 - c2| < r1 + r2), less the longest edge of every triangle
//    of such edges (3-clique) with an angle above PartOptions::skinny_angle_degrees, all
//    dropped at once. With edges ordered strictly by (length, indices) the two other edges
//    of a triangle come before its longest, so every dropped edge is bridged by earlier
//    ones and, by induction, by kept ones: the skeleton connects exactly what the
//    intersecting edges connected.
// 2. Thesis parts. Spheres with one or two skeleton neighbours are tubular: each connected
//    chain of them (stopped at dead ends and at branch points) is a part. Spheres with
//    three or more skeleton neighbours are branching: each connected set of them is a part.
// 3. 3D refinement (beyond the thesis). In a 3D model of more than a few dozen spheres
//    nearly every sphere has three or more skeleton neighbours (the thesis notes that its
//    2D rule only carries over to cylindrical and conical sections), so step 2 leaves a
//    hand -- palm and fingers -- as one branching part. Each branching part is therefore
//    split recursively by normalized cuts (Shi and Malik 2000) of its skeleton: the
//    Fiedler vector of the normalized affinity matrix (Lanczos, deflated of the known top
//    eigenvector), then a sweep along it; the sweep cut with the least
//        Ncut = cut / vol(A) + cut / vol(B)   (vol = sum of the affinities at a side's spheres)
//    is taken among those with
//    - Ncut < kMaxNormalizedCut,
//    - at least max(1, min_part_size) spheres and kMinSideVolume of the whole set's sum of
//      r^3 on each side (no crumb of small spheres at a rim is cut off),
//    - a valley of the cut profile: the sweep passes a section heavier than cut / kValley
//      on each side of it (a side the sweep passes no section of does not object). A tube
//      is held together about equally along its length, so it is not cut across; a finger
//      is held to the palm more weakly than along itself.
//    The sweep's sides need not be connected: the largest connected piece of each keeps
//    its side and the spheres of the other pieces go, frontier by frontier, to the side
//    they have more affinity to; the two connected sides are split in turn. The affinity
//    of a skeleton edge is
//        w = h^2 (h / r_min)^8 (h / r_max)^4,
//    h the radius of the circle where the two spheres meet (r_min when one holds the
//    other): the contact area, discounted for contacts narrow against either sphere --
//    the grooves between touching fingers (narrow against both) and a thin part entering a
//    thick one (narrow against the larger).
//    The exponents and constants were chosen on CGAL's hand, a closed fist whose four
//    curled fingers touch along their length, fitted with 100, 125, ..., 400 spheres
//    (fit_spheres): 10 of the 13 fits give the thumb, each finger and the palm parts of
//    their own (6 to 11 parts; not at 100, 125 and 325 spheres, where neighbouring fingers
//    stay together or with the palm). kMaxNormalizedCut 0.15 gives 8 of 13,
//    0.25 and 0.3 give 11 of 13 with up to 13 and 15 parts; kValley 0.75 gives 4 of 13,
//    0.95 (or no valley test) cuts the thick arms of the star in the tests in two.
//    Simplified sets (simplify_spheres) of the fist fuse its fingers (their error bound
//    is about a tenth of the hand) and only the thumb comes apart.
// 4. Spheres without skeleton edges (hidden in the union of others, duplicates, or not
//    meeting any other sphere): such a sphere joins the part of the sphere with skeleton
//    edges that it intersects and that has the least power at its centre (the power cell
//    its centre lies in); the rest form parts of their own, one per group of them that
//    intersect.
// 5. Parts with fewer than min_part_size spheres are merged, smallest first, into the
//    neighbouring part they share most skeleton edges with (ties: the larger part, then
//    the lower label). Parts without skeleton edges to another part stay.
// 6. Labels are numbered in the order of each part's lowest sphere index.
// A part never spans spheres of separate connected pieces of the union: every step joins
// spheres only through intersecting pairs. Every step is a fixed sequence of arithmetic
// on the input order, so the output is deterministic.
// Cost: the triangulation, the skeleton's triangles, per part tried a Lanczos run of at
// most kLanczosSteps steps (O(m kLanczosSteps^2) for m spheres), and for the spheres
// without skeleton edges a scan of all spheres each. Meant for simplified sets (hundreds
// to a few thousand spheres: 0.15 s for 2,173); the 28,265 dense spheres of the hand take
// about a minute and come out in some 260 parts, and there the Lanczos runs have not
// converged (60 steps give other, fewer parts).
#include "uos/match/sphere_parts.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <map>
#include <numeric>
#include <set>
#include <string>
#include <tuple>
#include <utility>

#include "uos/core/error.h"
#include "uos/match/internal/power_neighbours.h"

namespace uos {
namespace {

constexpr double kMaxNormalizedCut = 0.2;
constexpr double kMinSideVolume = 0.005;
constexpr double kValley = 0.85;
constexpr int kLanczosSteps = 120;
constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

using Graph = std::vector<std::vector<std::uint32_t>>;  // sorted adjacency lists

Vec3 centre(const SphereSet& s, std::uint32_t i) { return s.centers.row(Eigen::Index(i)).transpose(); }
double radius(const SphereSet& s, std::uint32_t i) { return s.radii[Eigen::Index(i)]; }

bool intersect(const SphereSet& s, std::uint32_t i, std::uint32_t j) {
    return (centre(s, i) - centre(s, j)).norm() < radius(s, i) + radius(s, j);
}

/// The radius of the circle where intersecting spheres @p i and @p j meet (the smaller
/// radius when one holds the other). Symmetric in i and j.
double contact_radius(const SphereSet& s, std::uint32_t i, std::uint32_t j) {
    if (j < i) std::swap(i, j);
    const double ri = radius(s, i), rj = radius(s, j), d = (centre(s, i) - centre(s, j)).norm();
    if (d <= std::abs(ri - rj)) return std::min(ri, rj);
    const double x = (d * d + ri * ri - rj * rj) / (2 * d);  // from c_i to the circle's plane
    return std::sqrt(std::max(0.0, ri * ri - x * x));
}

/// The affinity of a skeleton edge (see the top of the file), floored so that a grazing
/// contact still counts for a little.
double affinity(const SphereSet& s, std::uint32_t i, std::uint32_t j) {
    const double h = contact_radius(s, i, j);
    const double rmin = std::min(radius(s, i), radius(s, j)), rmax = std::max(radius(s, i), radius(s, j));
    const double a = std::pow(h / rmin, 8) * std::pow(h / rmax, 4);
    // Floored above zero: a sphere's weighted degree is never 0 (the spectral step divides
    // by it) and a grazing contact still pulls its sphere to a side.
    return std::max(h * h * std::max(a, 1e-12), 1e-300 * (1.0 + rmax * rmax));
}

void erase_edge(Graph& g, std::uint32_t i, std::uint32_t j) {
    g[i].erase(std::lower_bound(g[i].begin(), g[i].end(), j));
    g[j].erase(std::lower_bound(g[j].begin(), g[j].end(), i));
}

/// Step 1: the intersecting power neighbours minus the longest edge of each skinny triangle.
Graph skeleton(const SphereSet& s, double skinny_radians) {
    const Graph power = power_neighbours(s);
    const std::uint32_t n = std::uint32_t(s.size());
    Graph g(n);
    for (std::uint32_t i = 0; i < n; ++i)
        for (std::uint32_t j : power[i])
            if (intersect(s, i, j)) g[i].push_back(j);
    // Edges are ordered by (length, lower end, upper end), a strict order, so the two other
    // edges of a triangle come strictly before its longest: every dropped edge is bridged
    // by a path of earlier edges, and by induction by kept ones.
    auto key = [&](std::uint32_t i, std::uint32_t j) {
        return std::make_tuple((centre(s, i) - centre(s, j)).norm(), std::min(i, j), std::max(i, j));
    };
    std::vector<std::pair<std::uint32_t, std::uint32_t>> dropped;
    std::vector<std::uint32_t> common;
    for (std::uint32_t a = 0; a < n; ++a)
        for (std::uint32_t b : g[a]) {
            if (b <= a) continue;
            common.clear();
            std::set_intersection(g[a].begin(), g[a].end(), g[b].begin(), g[b].end(), std::back_inserter(common));
            for (std::uint32_t c : common) {
                if (c <= b) continue;
                const std::uint32_t v[3] = {a, b, c};
                double widest = 0;
                for (int k = 0; k < 3; ++k) {
                    const Vec3 p = centre(s, v[k]);
                    const Vec3 e1 = centre(s, v[(k + 1) % 3]) - p, e2 = centre(s, v[(k + 2) % 3]) - p;
                    widest = std::max(widest, std::atan2(e1.cross(e2).norm(), e1.dot(e2)));
                }
                if (widest <= skinny_radians) continue;
                std::pair<std::uint32_t, std::uint32_t> longest{a, b};
                for (const auto& e : {std::make_pair(a, c), std::make_pair(b, c)})
                    if (key(e.first, e.second) > key(longest.first, longest.second)) longest = e;
                dropped.push_back(longest);
            }
        }
    std::sort(dropped.begin(), dropped.end());
    dropped.erase(std::unique(dropped.begin(), dropped.end()), dropped.end());
    for (const auto& [i, j] : dropped) erase_edge(g, i, j);
    return g;
}

/// The connected pieces of the spheres with in[i] == @p tag, through skeleton edges
/// between two of them; each piece sorted, pieces in the order of their lowest sphere.
std::vector<std::vector<std::uint32_t>> components(const Graph& g, const std::vector<std::uint32_t>& in,
                                                   std::uint32_t tag, const std::vector<std::uint32_t>& seeds) {
    std::vector<std::vector<std::uint32_t>> out;
    std::vector<bool> seen(g.size(), false);
    std::vector<std::uint32_t> stack;
    for (std::uint32_t seed : seeds) {
        if (in[seed] != tag || seen[seed]) continue;
        std::vector<std::uint32_t> piece{seed};
        seen[seed] = true;
        stack.assign(1, seed);
        while (!stack.empty()) {
            const std::uint32_t i = stack.back();
            stack.pop_back();
            for (std::uint32_t j : g[i])
                if (in[j] == tag && !seen[j]) seen[j] = true, piece.push_back(j), stack.push_back(j);
        }
        std::sort(piece.begin(), piece.end());
        out.push_back(std::move(piece));
    }
    return out;
}

/// Step 3: recursive normalized cuts of one branching part.
class NormalizedCuts {
public:
    NormalizedCuts(const SphereSet& s, const Graph& g, std::uint32_t min_side)
        : s_(s), g_(g), min_side_(std::max<std::uint32_t>(1, min_side)), local_(s.size(), kNone),
          side_(s.size(), 0) {
        weight_.resize(g.size());
        for (std::uint32_t i = 0; i < g.size(); ++i)
            for (std::uint32_t j : g[i]) weight_[i].push_back(affinity(s, i, j));
        for (std::uint32_t i = 0; i < s.size(); ++i) total_volume_ += std::pow(radius(s, i), 3);
    }

    /// Appends the final pieces of @p part (sorted sphere indices) to @p out.
    void split(const std::vector<std::uint32_t>& part, std::vector<std::vector<std::uint32_t>>& out) {
        std::vector<std::vector<std::uint32_t>> todo{part};
        while (!todo.empty()) {
            std::vector<std::uint32_t> nodes = std::move(todo.back());
            todo.pop_back();
            std::vector<std::uint32_t> left;
            if (!cut(nodes, left)) {
                out.push_back(std::move(nodes));
                continue;
            }
            bisect(nodes, left);
            std::vector<std::vector<std::uint32_t>> pieces;
            for (std::uint32_t tag : {1u, 2u})
                for (auto& piece : components(g_, side_, tag, nodes)) pieces.push_back(std::move(piece));
            for (std::uint32_t i : nodes) side_[i] = 0;
            // Last pushed is split first; push in reverse so pieces are split in order.
            for (auto it = pieces.rbegin(); it != pieces.rend(); ++it) todo.push_back(std::move(*it));
        }
    }

private:
    /// Marks the spheres of the connected @p nodes with side_ 1 or 2, each side connected:
    /// the largest connected piece of @p left and of the rest keep their side; the other
    /// pieces' spheres are given, round by round, to the side they have most affinity to
    /// among their already placed neighbours.
    void bisect(const std::vector<std::uint32_t>& nodes, const std::vector<std::uint32_t>& left) {
        for (std::uint32_t i : nodes) side_[i] = 2;
        for (std::uint32_t i : left) side_[i] = 1;
        for (std::uint32_t tag : {1u, 2u}) {
            auto pieces = components(g_, side_, tag, nodes);
            const auto largest = std::max_element(pieces.begin(), pieces.end(), [](const auto& x, const auto& y) {
                return x.size() < y.size();
            });
            for (auto it = pieces.begin(); it != pieces.end(); ++it)
                if (it != largest)
                    for (std::uint32_t i : *it) side_[i] = 3;  // to be placed
        }
        // Rounds over the spheres to place that touch placed ones.
        std::vector<std::uint32_t> frontier, next;
        for (std::uint32_t i : nodes)
            if (side_[i] == 3 && touches_placed(i)) frontier.push_back(i);
        std::vector<std::pair<std::uint32_t, std::uint32_t>> placed;  // (sphere, side)
        while (!frontier.empty()) {
            placed.clear();
            for (std::uint32_t i : frontier) {
                double pull[3] = {0, 0, 0};
                for (std::size_t e = 0; e < g_[i].size(); ++e) {
                    const std::uint32_t t = side_[g_[i][e]];
                    if (t == 1 || t == 2) pull[t] += weight_[i][e];
                }
                placed.push_back({i, pull[1] > pull[2] ? 1u : pull[2] > pull[1] ? 2u : touches(i, 1) ? 1u : 2u});
            }
            next.clear();
            for (const auto& [i, tag] : placed) side_[i] = tag;
            for (const auto& [i, tag] : placed)
                for (std::uint32_t j : g_[i])
                    if (side_[j] == 3) side_[j] = 4, next.push_back(j);  // 4: queued
            for (std::uint32_t j : next) side_[j] = 3;
            std::sort(next.begin(), next.end());
            frontier.swap(next);
        }
    }

    bool touches_placed(std::uint32_t i) const {
        for (std::uint32_t j : g_[i])
            if (side_[j] == 1 || side_[j] == 2) return true;
        return false;
    }

    /// True when sphere @p i has a skeleton neighbour on side @p tag.
    bool touches(std::uint32_t i, std::uint32_t tag) const {
        for (std::uint32_t j : g_[i])
            if (side_[j] == tag) return true;
        return false;
    }

    /// The best admissible sweep cut of @p nodes (connected); false when there is none
    /// below kMaxNormalizedCut. @p left receives one side.
    bool cut(const std::vector<std::uint32_t>& nodes, std::vector<std::uint32_t>& left) {
        const std::size_t m = nodes.size();
        if (m < 2 * std::size_t(min_side_)) return false;
        double part_volume = 0;
        for (std::uint32_t i : nodes) part_volume += std::pow(radius(s_, i), 3);
        const double min_volume = kMinSideVolume * total_volume_;
        if (part_volume < 2 * min_volume) return false;
        for (std::size_t a = 0; a < m; ++a) local_[nodes[a]] = std::uint32_t(a);
        Eigen::VectorXd degree = Eigen::VectorXd::Zero(Eigen::Index(m));
        for (std::size_t a = 0; a < m; ++a)
            for (std::size_t k = 0; k < g_[nodes[a]].size(); ++k)
                if (local_[g_[nodes[a]][k]] != kNone) degree[Eigen::Index(a)] += weight_[nodes[a]][k];
        const Eigen::VectorXd f = fiedler(nodes, degree);
        std::vector<std::uint32_t> order(m);
        std::iota(order.begin(), order.end(), 0u);
        std::sort(order.begin(), order.end(), [&](std::uint32_t x, std::uint32_t y) {
            return f[x] < f[y] || (f[x] == f[y] && x < y);
        });
        // Sweep: move spheres to the left side in order, keeping cut and volumes.
        std::vector<bool> is_left(m, false);
        const double total = degree.sum();
        std::vector<double> section(m - 1), ncut(m - 1, std::numeric_limits<double>::infinity());
        double vol = 0, mass = 0, across = 0;  // across: weight of the edges between the sides
        for (std::size_t k = 0; k + 1 < m; ++k) {
            const std::uint32_t a = order[k], i = nodes[a];
            is_left[a] = true;
            vol += degree[a];
            mass += std::pow(radius(s_, i), 3);
            for (std::size_t e = 0; e < g_[i].size(); ++e) {
                const std::uint32_t b = local_[g_[i][e]];
                if (b != kNone) across += is_left[b] ? -weight_[i][e] : weight_[i][e];
            }
            section[k] = across;
            if (k + 1 < min_side_ || m - k - 1 < min_side_) continue;
            if (mass < min_volume || part_volume - mass < min_volume) continue;
            ncut[k] = across / vol + across / (total - vol);
        }
        // A cut must be a valley of the profile of sections: the sweep passes sections heavier
        // than its own / kValley on both sides of it (a side without any does not object).
        const double inf = std::numeric_limits<double>::infinity();
        std::vector<double> before(m - 1, inf), after(m - 1, inf);  // max of section over j < k, j > k
        for (std::size_t k = 1; k + 1 < m; ++k) before[k] = std::max(k > 1 ? before[k - 1] : -inf, section[k - 1]);
        for (std::size_t k = m - 2; k-- > 0;) after[k] = std::max(k + 3 < m ? after[k + 1] : -inf, section[k + 1]);
        double best = kMaxNormalizedCut;
        std::size_t best_k = m;
        for (std::size_t k = 0; k + 1 < m; ++k)
            if (ncut[k] < best && section[k] <= kValley * before[k] && section[k] <= kValley * after[k])
                best = ncut[k], best_k = k;
        for (std::uint32_t i : nodes) local_[i] = kNone;
        if (best_k == m) return false;
        left.clear();
        for (std::size_t k = 0; k <= best_k; ++k) left.push_back(nodes[order[k]]);
        std::sort(left.begin(), left.end());
        return true;
    }

    /// The Fiedler vector D^-1/2 v of the part, v the eigenvector of the second largest
    /// eigenvalue of N = D^-1/2 W D^-1/2 (the largest is 1 with v1 ~ D^1/2 1): Lanczos with
    /// full reorthogonalisation in the complement of v1, from the centres' coordinate along
    /// their principal axis plus a fixed scramble of the indices.
    Eigen::VectorXd fiedler(const std::vector<std::uint32_t>& nodes, const Eigen::VectorXd& degree) const {
        const Eigen::Index m = Eigen::Index(nodes.size());
        const Eigen::VectorXd isd = degree.cwiseSqrt().cwiseInverse();
        const Eigen::VectorXd v1 = degree.cwiseSqrt().normalized();
        auto apply = [&](const Eigen::VectorXd& x) {
            Eigen::VectorXd y = Eigen::VectorXd::Zero(m);
            for (Eigen::Index a = 0; a < m; ++a) {
                const std::uint32_t i = nodes[std::size_t(a)];
                for (std::size_t e = 0; e < g_[i].size(); ++e) {
                    const std::uint32_t b = local_[g_[i][e]];
                    if (b != kNone) y[a] += weight_[i][e] * isd[a] * isd[Eigen::Index(b)] * x[Eigen::Index(b)];
                }
            }
            return y;
        };
        Vec3 mean = Vec3::Zero();
        for (std::uint32_t i : nodes) mean += centre(s_, i);
        mean /= double(m);
        Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
        for (std::uint32_t i : nodes) cov += (centre(s_, i) - mean) * (centre(s_, i) - mean).transpose();
        const Vec3 axis = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvectors().col(2);
        Eigen::VectorXd q(m), scramble(m);
        for (Eigen::Index a = 0; a < m; ++a) {
            const std::uint32_t i = nodes[std::size_t(a)];
            q[a] = (centre(s_, i) - mean).dot(axis);
            scramble[a] = double((std::uint64_t(i) * 2654435761u) % 1000u) / 1000.0 - 0.5;
        }
        if (q.norm() > 0) q.normalize();
        q += 0.1 * scramble.normalized();
        q -= v1.dot(q) * v1;
        if (!(q.norm() > 1e-12)) q = scramble - v1.dot(scramble) * v1;
        const int steps = int(std::min<Eigen::Index>(m - 1, kLanczosSteps));
        Eigen::MatrixXd basis(m, steps);
        std::vector<double> alpha, beta;
        q.normalize();
        for (int j = 0; j < steps; ++j) {
            basis.col(j) = q;
            Eigen::VectorXd z = apply(q);
            alpha.push_back(q.dot(z));
            for (int pass = 0; pass < 2; ++pass) {
                z -= basis.leftCols(j + 1) * (basis.leftCols(j + 1).transpose() * z);
                z -= v1.dot(z) * v1;
            }
            const double b = z.norm();
            if (j + 1 == steps || !(b > 1e-10)) break;
            beta.push_back(b);
            q = z / b;
        }
        const Eigen::Index k = Eigen::Index(alpha.size());
        Eigen::MatrixXd t = Eigen::MatrixXd::Zero(k, k);
        for (Eigen::Index a = 0; a < k; ++a) {
            t(a, a) = alpha[std::size_t(a)];
            if (a + 1 < k) t(a, a + 1) = t(a + 1, a) = beta[std::size_t(a)];
        }
        const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(t);
        const Eigen::VectorXd v = basis.leftCols(k) * es.eigenvectors().col(k - 1);
        return v.cwiseProduct(isd);
    }

    const SphereSet& s_;
    const Graph& g_;
    std::uint32_t min_side_;
    std::vector<std::vector<double>> weight_;  // parallel to g_
    double total_volume_ = 0;                  // sum of r^3 over the whole set
    std::vector<std::uint32_t> local_;         // sphere -> index in the part being cut
    std::vector<std::uint32_t> side_;
};

/// Step 4: labels for the spheres without skeleton edges; @p count grows by the new parts.
void attach_isolated(const SphereSet& s, const Graph& g, std::vector<std::uint32_t>& label, std::uint32_t& count) {
    const std::uint32_t n = std::uint32_t(s.size());
    std::vector<std::uint32_t> linked, alone;
    for (std::uint32_t i = 0; i < n; ++i) (g[i].empty() ? alone : linked).push_back(i);
    std::vector<std::uint32_t> lonely;
    for (std::uint32_t i : alone) {
        std::uint32_t best = kNone;
        double best_power = std::numeric_limits<double>::infinity();
        for (std::uint32_t j : linked) {
            if (!intersect(s, i, j)) continue;
            const double power = (centre(s, i) - centre(s, j)).squaredNorm() - radius(s, j) * radius(s, j);
            if (power < best_power) best_power = power, best = j;
        }
        if (best != kNone) label[i] = label[best];
        else lonely.push_back(i);
    }
    // Groups of lonely spheres that intersect one another.
    for (std::size_t a = 0; a < lonely.size(); ++a) {
        if (label[lonely[a]] != kNone) continue;
        label[lonely[a]] = count;
        std::vector<std::uint32_t> stack{lonely[a]};
        while (!stack.empty()) {
            const std::uint32_t i = stack.back();
            stack.pop_back();
            for (std::size_t b = a + 1; b < lonely.size(); ++b)
                if (label[lonely[b]] == kNone && intersect(s, i, lonely[b]))
                    label[lonely[b]] = count, stack.push_back(lonely[b]);
        }
        ++count;
    }
}

/// Step 5: merge parts below @p min_size into the neighbour they share most skeleton edges with.
void merge_small_parts(const Graph& g, std::uint32_t min_size, std::vector<std::uint32_t>& label, std::uint32_t count) {
    if (min_size <= 1) return;
    std::vector<std::uint32_t> size(count, 0);
    for (std::uint32_t l : label) ++size[l];
    std::vector<std::map<std::uint32_t, std::uint32_t>> shared(count);  // part -> neighbour -> edges
    for (std::uint32_t i = 0; i < g.size(); ++i)
        for (std::uint32_t j : g[i])
            if (label[i] != label[j]) ++shared[label[i]][label[j]];
    std::vector<std::uint32_t> into(count);  // union-find of merged parts
    std::iota(into.begin(), into.end(), 0u);
    std::set<std::pair<std::uint32_t, std::uint32_t>> small;  // (size, part)
    for (std::uint32_t p = 0; p < count; ++p)
        if (size[p] < min_size) small.insert({size[p], p});
    while (!small.empty()) {
        const std::uint32_t p = small.begin()->second;
        small.erase(small.begin());
        if (shared[p].empty()) continue;  // a component of its own
        std::uint32_t q = kNone;
        for (const auto& [nb, edges] : shared[p])
            if (q == kNone || std::make_tuple(edges, size[nb], -std::int64_t(nb)) >
                                  std::make_tuple(shared[p][q], size[q], -std::int64_t(q)))
                q = nb;
        small.erase({size[q], q});
        for (const auto& [nb, edges] : shared[p]) {
            shared[nb].erase(p);
            if (nb == q) continue;
            shared[q][nb] += edges;
            shared[nb][q] += edges;
        }
        shared[p].clear();
        size[q] += size[p];
        into[p] = q;
        if (size[q] < min_size) small.insert({size[q], q});
    }
    for (std::uint32_t& l : label)
        while (into[l] != l) l = into[l];
}

}  // namespace

SphereParts segment_spheres(const SphereSet& spheres, const PartOptions& options) {
    validate_spheres(spheres, "segment");
    if (!(options.skinny_angle_degrees > 90.0 && options.skinny_angle_degrees < 180.0))
        throw Error("segment: skinny angle " + std::to_string(options.skinny_angle_degrees) +
                    " degrees is outside (90, 180)");
    const std::uint32_t n = std::uint32_t(spheres.size());
    SphereParts out;
    if (n == 0) return out;
    const Graph g = skeleton(spheres, options.skinny_angle_degrees * M_PI / 180.0);

    // Step 2 (thesis): 1 = tubular, 2 = branching, 0 = no skeleton edge.
    std::vector<std::uint32_t> kind(n);
    for (std::uint32_t i = 0; i < n; ++i) kind[i] = g[i].empty() ? 0 : g[i].size() <= 2 ? 1 : 2;
    std::vector<std::uint32_t> all(n);
    std::iota(all.begin(), all.end(), 0u);
    std::vector<std::vector<std::uint32_t>> parts = components(g, kind, 1, all);
    NormalizedCuts cuts(spheres, g, options.min_part_size);
    for (const auto& branching : components(g, kind, 2, all)) cuts.split(branching, parts);

    std::vector<std::uint32_t> label(n, kNone);
    std::uint32_t count = 0;
    for (const auto& part : parts) {
        for (std::uint32_t i : part) label[i] = count;
        ++count;
    }
    attach_isolated(spheres, g, label, count);
    for (std::uint32_t& l : label)
        if (l == kNone) l = count++;  // never expected; keeps every sphere labelled
    merge_small_parts(g, options.min_part_size, label, count);

    // Step 6: number the parts by their lowest sphere.
    std::vector<std::uint32_t> renumber(count, kNone);
    out.part.resize(n);
    for (std::uint32_t i = 0; i < n; ++i) {
        if (renumber[label[i]] == kNone) renumber[label[i]] = out.count++;
        out.part[i] = renumber[label[i]];
    }
    return out;
}

}  // namespace uos
