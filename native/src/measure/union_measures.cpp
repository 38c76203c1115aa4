#include "uos/measure/union_measures.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Regular_triangulation_3.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/parallel_sort.h>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "uos/core/error.h"

// Method (exact up to rounding, no quadrature in the polar direction):
//
// The union's boundary is the exposed part E_i of every sphere S_i: the unit directions u
// from c_i not strictly inside any cap {u . n_ij > cos a_ij} cut by another ball j. With
// x = c_i + r_i u and n = u, the divergence theorem turns volume, first and second moments
// into integrals over E_i of polynomials of degree <= 4 in u, so every sphere needs the
// 35 moments M_a = int_E u^a dOmega (|a| <= 4).
//
// Only the neighbours of i in the power diagram (regular triangulation) of the balls cut
// E_i. E_i is bounded by circle arcs: the parts of each cap circle not inside another cap
// (found by intersecting the circles pairwise). On the sphere, u^a - mean(u^a) =
// Lap_S g_a for a polynomial g_a of the same degree (solved once, below), so Stokes gives
// int_E u^a = mean(u^a) |E| + boundary integral of grad g_a . conormal. Along a circle arc
// that integrand is a trigonometric polynomial of degree <= 4 in the arc angle, integrated
// exactly by 9 equispaced samples with arc-dependent weights. The solid angle |E| itself
// uses the Green function log(1 - u.s) of the sphere (Lap_S = -1 away from s), with its
// arc integral in closed form and s picked far from every circle; s adds 4 pi when it lies
// in E.
//
// The only approximations are floating-point rounding and a 1e-12 tolerance that treats
// coincident cap circles (from distinct balls through one circle) as one.

namespace uos {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kMono = 35;   // monomials x^a y^b z^c with a + b + c <= 4
constexpr int kMono3 = 20;  // those of degree <= 3 (listed first)
constexpr int kNodes = 9;   // samples per circle: exact for trigonometric degree <= 4
/// Exact method: the bound covers rounding (measured errors are near 1e-13, see the tests).
constexpr double kStatedRelativeAccuracy = 1e-8;

/// Monomials in u up to degree 4, and for each one the gradient of its spherical Poisson
/// solution g_a (Lap_S g_a = u^a - mean(u^a)) in the basis of monomials of degree <= 3.
struct MonomialTables {
    std::array<std::array<int, 3>, kMono> exps{};
    int index[5][5][5];
    std::array<double, kMono> mean{};                      // mean of u^a over the sphere
    std::array<std::array<double, 3 * kMono3>, kMono> grad{};  // [a][d * 20 + b]
    double binom[5][5] = {};

    MonomialTables() {
        for (auto& p : index)
            for (auto& q : p)
                for (int& v : q) v = -1;
        int n = 0;
        for (int deg = 0; deg <= 4; ++deg)
            for (int a = deg; a >= 0; --a)
                for (int b = deg - a; b >= 0; --b) {
                    exps[n] = {a, b, deg - a - b};
                    index[a][b][deg - a - b] = n++;
                }
        for (int i = 0; i <= 4; ++i) {
            binom[i][0] = 1;
            for (int j = 1; j <= i; ++j) binom[i][j] = binom[i - 1][j - 1] + (j <= i - 1 ? binom[i - 1][j] : 0.0);
        }
        for (int m = 0; m < kMono; ++m) {
            const auto& e = exps[m];
            if (e[0] % 2 || e[1] % 2 || e[2] % 2) continue;
            const double a = e[0] / 2 + 0.5, b = e[1] / 2 + 0.5, c = e[2] / 2 + 0.5;
            mean[m] = 2 * std::tgamma(a) * std::tgamma(b) * std::tgamma(c) / std::tgamma(a + b + c) / (4 * kPi);
        }
        for (int deg = 1; deg <= 4; ++deg) solve_degree(deg);
    }

    int first(int deg) const { return deg * (deg + 1) * (deg + 2) / 6; }  // first index of a degree

    /// Lap_S on homogeneous polynomials of degree m: P -> |x|^2 Lap P - m (m + 1) P.
    void solve_degree(int m) {
        const int f = first(m), count = (m + 1) * (m + 2) / 2;
        Eigen::MatrixXd L = Eigen::MatrixXd::Zero(count, count);
        for (int col = 0; col < count; ++col) {
            const auto e = exps[f + col];
            L(col, col) -= m * (m + 1);
            for (int d = 0; d < 3; ++d) {
                if (e[d] < 2) continue;
                auto q = e;
                q[d] -= 2;
                const double w = e[d] * (e[d] - 1);
                for (int s = 0; s < 3; ++s) {  // times x^2 + y^2 + z^2
                    auto t = q;
                    t[s] += 2;
                    L(index[t[0]][t[1]][t[2]] - f, col) += w;
                }
            }
        }
        // |x|^m for even m, as the lift of the constant 1.
        Eigen::VectorXd one = Eigen::VectorXd::Zero(count);
        if (m == 2) {
            for (int s = 0; s < 3; ++s) {
                std::array<int, 3> t{0, 0, 0};
                t[s] = 2;
                one[index[t[0]][t[1]][t[2]] - f] = 1;
            }
        } else if (m == 4) {
            for (int s = 0; s < 3; ++s)
                for (int t = 0; t < 3; ++t) {
                    std::array<int, 3> q{0, 0, 0};
                    q[s] += 2;
                    q[t] += 2;
                    one[index[q[0]][q[1]][q[2]] - f] += 1;
                }
        }
        const Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> solver(L);
        for (int row = 0; row < count; ++row) {
            Eigen::VectorXd rhs = Eigen::VectorXd::Zero(count);
            rhs[row] = 1;
            rhs -= mean[f + row] * one;
            const Eigen::VectorXd g = solver.solve(rhs);
            auto& out = grad[f + row];
            out.fill(0);
            for (int c = 0; c < count; ++c) {
                const auto e = exps[f + c];
                for (int d = 0; d < 3; ++d) {
                    if (e[d] == 0) continue;
                    auto q = e;
                    q[d] -= 1;
                    out[d * kMono3 + index[q[0]][q[1]][q[2]]] += g[c] * e[d];
                }
            }
        }
    }
};

const MonomialTables& tables() {
    static const MonomialTables t;
    return t;
}

/// The 20 monomials of degree <= 3 at @p u, in table order.
inline void monomials3(const Vec3& u, double* out) {
    const double x = u.x(), y = u.y(), z = u.z();
    out[0] = 1;
    out[1] = x, out[2] = y, out[3] = z;
    out[4] = x * x, out[5] = x * y, out[6] = x * z, out[7] = y * y, out[8] = y * z, out[9] = z * z;
    out[10] = x * x * x, out[11] = x * x * y, out[12] = x * x * z, out[13] = x * y * y, out[14] = x * y * z;
    out[15] = x * z * z, out[16] = y * y * y, out[17] = y * y * z, out[18] = y * z * z, out[19] = z * z * z;
}

/// Neighbour lists (compressed rows) in the power diagram of the balls, and which balls
/// have a cell at all.
struct Neighbours {
    std::vector<std::size_t> offset;
    std::vector<std::uint32_t> index;
    std::vector<char> hidden;  ///< no power cell: the ball adds nothing to the union's boundary
};

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Triangulation_vertex_base_with_info_3<std::uint32_t, K, CGAL::Regular_triangulation_vertex_base_3<K>>;
using Cb = CGAL::Regular_triangulation_cell_base_3<K>;
using Tds = CGAL::Triangulation_data_structure_3<Vb, Cb>;  // sequential: the parallel one was slower here
using Regular = CGAL::Regular_triangulation_3<K, Tds>;

/// The union's boundary on sphere i is the part of S_i inside i's power cell (the cell is
/// where i's power |x - c|^2 - r^2 is least, and on S_i that power is 0 while it is
/// positive outside every other ball). So only the balls adjacent in the regular
/// triangulation of the weighted centres cut S_i, however many balls overlap it (sets made
/// from Delaunay spheres have thousands of overlapping balls per ball but ~15 power neighbours).
Neighbours find_neighbours(const SphereSet& s, const Progress& progress) {
    const std::size_t n = s.size();
    Neighbours out;
    out.offset.assign(n + 1, 0);
    out.hidden.assign(n, 1);
    std::vector<std::pair<K::Weighted_point_3, std::uint32_t>> input(n);
    for (std::size_t i = 0; i < n; ++i) {
        const auto c = s.centers.row(Eigen::Index(i));
        const double r = s.radii[Eigen::Index(i)];
        input[i] = {K::Weighted_point_3(K::Point_3(c[0], c[1], c[2]), r * r), std::uint32_t(i)};
    }
    Regular rt;
    const std::size_t batch = std::max<std::size_t>(50000, n / 8);
    for (std::size_t begin = 0; begin < n; begin += batch) {
        progress.report("measure", 0.3 * double(begin) / double(n));
        rt.insert(input.begin() + std::ptrdiff_t(begin), input.begin() + std::ptrdiff_t(std::min(n, begin + batch)));
    }
    for (auto v = rt.finite_vertices_begin(); v != rt.finite_vertices_end(); ++v) out.hidden[v->info()] = 0;
    if (rt.dimension() < 1) return out;
    std::vector<std::pair<std::uint32_t, std::uint32_t>> edges;
    edges.reserve(rt.number_of_vertices() * 8);
    for (auto e = rt.finite_edges_begin(); e != rt.finite_edges_end(); ++e) {
        const std::uint32_t a = e->first->vertex(e->second)->info(), b = e->first->vertex(e->third)->info();
        edges.emplace_back(a, b);
        ++out.offset[a + 1];
        ++out.offset[b + 1];
    }
    for (std::size_t i = 0; i < n; ++i) out.offset[i + 1] += out.offset[i];
    out.index.resize(out.offset[n]);
    std::vector<std::size_t> fill(out.offset.begin(), out.offset.end() - 1);
    for (const auto& [a, b] : edges) {
        out.index[fill[a]++] = b;
        out.index[fill[b]++] = a;
    }
    return out;
}

/// A cap cut from the sphere by a neighbour: {u : u . n > ca}, with a frame (e1, e2) of its circle.
struct Cap {
    Vec3 n, e1, e2;
    double ca, sa;
    std::uint32_t id;
};

/// Per-thread scratch of the arrangement on one sphere.
struct Scratch {
    std::vector<Cap> caps;
    std::vector<std::pair<double, double>> cover;
    std::vector<std::pair<double, double>> arcs;    // exposed arcs of all exposed circles
    std::vector<std::pair<int, int>> circle_arcs;   // (cap, first arc), one per exposed circle
};

/// Sums of one sphere's (or many spheres') contributions, in coordinates about the reference point.
struct Sums {
    double area = 0, volume = 0;
    double s[3] = {0, 0, 0};
    double q[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
    void add(const Sums& o) {
        area += o.area;
        volume += o.volume;
        for (int a = 0; a < 3; ++a) {
            s[a] += o.s[a];
            for (int b = 0; b < 3; ++b) q[a][b] += o.q[a][b];
        }
    }
};

/// Antiderivative of 1 / (p - R cos x), p > R >= 0, continuous in x.
inline double inverse_cos_integral(double x, double k, double scale) {
    return scale * (0.5 * x + std::atan((k - 1) * std::sin(x) / ((k + 1) + (1 - k) * std::cos(x))));
}

/// int_E u^a dOmega for all 35 monomials over the exposed part of sphere @p i.
/// Returns false when nothing of the sphere is exposed.
bool exposed_moments(const SphereSet& s, std::size_t i, const Neighbours& nb, const std::vector<char>& buried,
                     Scratch& w, std::array<double, kMono>& M) {
    const auto& T = tables();
    const Vec3 ci = s.centers.row(Eigen::Index(i)).transpose();
    const double ri = s.radii[Eigen::Index(i)];
    w.caps.clear();
    for (std::size_t e = nb.offset[i]; e < nb.offset[i + 1]; ++e) {
        const std::uint32_t j = nb.index[e];
        if (buried[j]) continue;
        const double rj = s.radii[Eigen::Index(j)];
        const Vec3 v = s.centers.row(Eigen::Index(j)).transpose() - ci;
        const double d = v.norm();
        // Within a relative 1e-12 two spheres are the same, or one holds the other: the
        // caps of so nearly coincident spheres would be ill-conditioned.
        const double eps = 1e-12 * std::max(ri, rj);
        const bool j_in_i = d + rj <= ri + eps, i_in_j = d + ri <= rj + eps;
        if (j_in_i && i_in_j) {  // the same sphere up to rounding: the lower index counts
            if (j < i) return false;
            continue;
        }
        if (j_in_i) continue;      // j inside i: does not reach S_i
        if (i_in_j) return false;  // (buried, but guard against rounding)
        const double ca = ((ri - rj) * (ri + rj) + d * d) / (2 * ri * d);
        if (ca >= 1) continue;
        if (ca <= -1) return false;
        Cap c;
        c.n = v / d;
        c.ca = ca;
        c.sa = std::sqrt(std::max(0.0, (1 - ca) * (1 + ca)));
        c.id = j;
        c.e1 = (std::abs(c.n.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY()).cross(c.n).normalized();
        c.e2 = c.n.cross(c.e1);
        w.caps.push_back(c);
    }
    M.fill(0);
    if (w.caps.empty()) {
        for (int a = 0; a < kMono; ++a) M[a] = 4 * kPi * T.mean[a];
        return true;
    }
    // Large caps first: they cover other circles soonest.
    std::sort(w.caps.begin(), w.caps.end(), [](const Cap& a, const Cap& b) { return a.ca < b.ca || (a.ca == b.ca && a.id < b.id); });
    const double tol = 1e-12;
    w.arcs.clear();
    w.circle_arcs.clear();
    const int nc = int(w.caps.size());
    for (int a = 0; a < nc; ++a) {
        const Cap& cj = w.caps[a];
        w.cover.clear();
        bool full = false;
        for (int b = 0; b < nc && !full; ++b) {
            if (b == a) continue;
            const Cap& ck = w.caps[b];
            const double b1 = cj.sa * cj.e1.dot(ck.n), b2 = cj.sa * cj.e2.dot(ck.n);
            const double nn = cj.n.dot(ck.n);
            const double t = ck.ca - cj.ca * nn;  // covered where R cos(psi - psi0) > t
            const double R = std::sqrt(b1 * b1 + b2 * b2);
            if (R <= tol) {  // coaxial circles
                if (std::abs(t) <= tol) {
                    if (nn > 0 && ck.id < cj.id) full = true;  // the same cap twice: keep the lower index
                } else if (t < 0) {
                    full = true;
                }
                continue;
            }
            if (t >= R) continue;
            if (t <= -R) {
                full = true;
                continue;
            }
            const double h = std::acos(t / R), psi0 = std::atan2(b2, b1);
            double lo = psi0 - h, hi = psi0 + h;
            if (lo < 0) lo += 2 * kPi, hi += 2 * kPi;
            if (hi > 2 * kPi) {
                w.cover.emplace_back(lo, 2 * kPi);
                w.cover.emplace_back(0.0, hi - 2 * kPi);
            } else {
                w.cover.emplace_back(lo, hi);
            }
        }
        if (full) continue;
        std::sort(w.cover.begin(), w.cover.end());
        const int first = int(w.arcs.size());
        double at = 0;
        for (const auto& [lo, hi] : w.cover) {
            if (lo > at) w.arcs.emplace_back(at, lo);
            at = std::max(at, hi);
        }
        if (at < 2 * kPi) w.arcs.emplace_back(at, 2 * kPi);
        if (int(w.arcs.size()) > first) w.circle_arcs.emplace_back(a, first);
    }
    if (w.circle_arcs.empty()) return false;  // every circle is covered: the caps cover the sphere

    // A pole s for the Green function, far from every exposed circle.
    auto score = [&](const Vec3& sv) {
        double best = 1e300;
        for (const auto& ca : w.circle_arcs) {
            const Cap& c = w.caps[ca.first];
            const double sn = sv.dot(c.n);
            best = std::min(best, 1 - c.ca * sn - c.sa * std::sqrt(std::max(0.0, 1 - sn * sn)));
        }
        return best;
    };
    Vec3 pole = Vec3::UnitZ();
    double best = -1;
    for (int x = -1; x <= 1; ++x)
        for (int y = -1; y <= 1; ++y)
            for (int z = -1; z <= 1; ++z) {
                if (!x && !y && !z) continue;
                const Vec3 sv = Vec3(x, y, z).normalized();
                const double sc = score(sv);
                if (sc > best) best = sc, pole = sv;
            }
    if (best < 1e-3) {  // crowded sphere: try a finer set of directions
        const double golden = kPi * (3.0 - std::sqrt(5.0));
        for (int k = 0; k < 512; ++k) {
            const double z = 1.0 - (2.0 * k + 1.0) / 512.0, rho = std::sqrt(1 - z * z);
            const Vec3 sv(rho * std::cos(golden * k), rho * std::sin(golden * k), z);
            const double sc = score(sv);
            if (sc > best) best = sc, pole = sv;
        }
    }
    bool pole_exposed = true;
    for (const Cap& c : w.caps)
        if (pole.dot(c.n) > c.ca) {
            pole_exposed = false;
            break;
        }

    static const auto nodes = [] {
        std::array<std::pair<double, double>, kNodes> v{};
        for (int m = 0; m < kNodes; ++m) v[m] = {std::cos(2 * kPi * m / kNodes), std::sin(2 * kPi * m / kNodes)};
        return v;
    }();
    double solid = pole_exposed ? 4 * kPi : 0.0;
    double B[3][kMono3] = {};
    for (std::size_t ca = 0; ca < w.circle_arcs.size(); ++ca) {
        const Cap& c = w.caps[w.circle_arcs[ca].first];
        const int first = w.circle_arcs[ca].second;
        const int last = ca + 1 < w.circle_arcs.size() ? w.circle_arcs[ca + 1].second : int(w.arcs.size());
        // Green-function term, in closed form.
        const double sn = pole.dot(c.n), A = c.ca * sn;
        const double g1 = c.sa * pole.dot(c.e1), g2 = c.sa * pole.dot(c.e2);
        const double R = std::sqrt(g1 * g1 + g2 * g2), psi0 = std::atan2(g2, g1);
        const double p = 1 - A, pm = std::max(p - R, 1e-300);
        const double k = std::sqrt((p + R) / pm), scale = 2 / std::sqrt(pm * (p + R));
        // Weights of the 9 samples that integrate a trigonometric polynomial of degree <= 4 over the arcs.
        double W[kNodes] = {};
        for (int q = first; q < last; ++q) {
            const auto [a, b] = w.arcs[q];
            solid += c.ca * (b - a) + (sn - c.ca) * (inverse_cos_integral(b - psi0, k, scale) -
                                                     inverse_cos_integral(a - psi0, k, scale));
            const double cb = std::cos(b), sb = std::sin(b), cA = std::cos(a), sA = std::sin(a);
            for (int m = 0; m < kNodes; ++m) {
                const auto [cm, sm] = nodes[m];
                double sum = 0;
                for (int end = 0; end < 2; ++end) {
                    const double ct = end ? cb * cm + sb * sm : cA * cm + sA * sm;
                    const double st = end ? sb * cm - cb * sm : sA * cm - cA * sm;
                    double s0 = 0, s1 = st, part = st;  // sin(k t) by recurrence
                    for (int kk = 2; kk <= 4; ++kk) {
                        const double s2 = 2 * ct * s1 - s0;
                        part += s2 / kk;
                        s0 = s1, s1 = s2;
                    }
                    sum += end ? part : -part;
                }
                W[m] += ((b - a) + 2 * sum) / kNodes;
            }
        }
        for (int m = 0; m < kNodes; ++m) {
            if (W[m] == 0) continue;
            const auto [cm, sm] = nodes[m];
            const Vec3 u = c.ca * c.n + c.sa * (cm * c.e1 + sm * c.e2);
            const Vec3 nu = W[m] * (c.n - c.ca * u);  // conormal times sin(a), times the weight
            double mono[kMono3];
            monomials3(u, mono);
            for (int d = 0; d < 3; ++d)
                for (int b = 0; b < kMono3; ++b) B[d][b] += nu[d] * mono[b];
        }
    }
    M[0] = solid;
    for (int a = 1; a < kMono; ++a) {
        double v = T.mean[a] * solid;
        const auto& G = T.grad[a];
        for (int d = 0; d < 3; ++d)
            for (int b = 0; b < kMono3; ++b) v += G[d * kMono3 + b] * B[d][b];
        M[a] = v;
    }
    return true;
}

/// Powers 0..4 of a sphere's centre coordinates and radius.
struct Powers {
    double c[3][5], r[5];
    Powers(const Vec3& centre, double radius) {
        for (int d = 0; d < 3; ++d) {
            c[d][0] = 1;
            for (int p = 1; p < 5; ++p) c[d][p] = c[d][p - 1] * centre[d];
        }
        r[0] = 1;
        for (int p = 1; p < 5; ++p) r[p] = r[p - 1] * radius;
    }
};

/// int_E x^e u_k dOmega with x = c + r u, expanded binomially into the moments @p M.
double moment(const std::array<double, kMono>& M, const Powers& P, std::array<int, 3> e, int k) {
    const auto& T = tables();
    double sum = 0;
    for (int i = 0; i <= e[0]; ++i)
        for (int j = 0; j <= e[1]; ++j)
            for (int l = 0; l <= e[2]; ++l) {
                std::array<int, 3> q{i, j, l};
                q[k] += 1;
                sum += T.binom[e[0]][i] * T.binom[e[1]][j] * T.binom[e[2]][l] * P.c[0][e[0] - i] * P.c[1][e[1] - j] *
                       P.c[2][e[2] - l] * P.r[i + j + l] * M[T.index[q[0]][q[1]][q[2]]];
            }
    return sum;
}


}  // namespace

/// @p s with every centre moved by up to 1e-9 of its radius (a fixed pseudo-random
/// direction per index). Sets made by Delaunay of lattice points have many spheres through
/// one circle, or through circles a rounding error apart, where the exposed arcs are
/// ill-defined; the jitter puts them in general position and moves the boundary by at most
/// 2e-9 of a radius (covered by the stated accuracy).
SphereSet jittered(const SphereSet& s) {
    SphereSet out = s;
    for (std::size_t i = 0; i < s.size(); ++i) {
        std::uint64_t h = 0x9E3779B97F4A7C15ull * (i + 1);
        for (int d = 0; d < 3; ++d) {
            h ^= h >> 31;
            h *= 0xBF58476D1CE4E5B9ull;
            h ^= h >> 29;
            const double u = double(h >> 11) * 0x1.0p-53 * 2.0 - 1.0;  // in [-1, 1)
            out.centers(Eigen::Index(i), d) += 1e-9 * s.radii[Eigen::Index(i)] * u;
        }
    }
    return out;
}

UnionMeasures measure_union(const SphereSet& input, double relative_accuracy, const Progress& progress) {
    validate_spheres(input, "measure union");
    // Of spheres sharing a centre only the largest adds to the union; jittering copies apart
    // would leave clusters of nearly identical spheres, slow to cut and ill-conditioned.
    const SphereSet spheres = jittered(merge_concentric(input));
    if (!(relative_accuracy > 0))
        throw Error("measure union: relative accuracy must be positive, got " + std::to_string(relative_accuracy));
    UnionMeasures out;
    out.relative_accuracy = kStatedRelativeAccuracy;
    const std::size_t n = spheres.size();
    progress.report("measure", 0.0);
    if (n == 0) {
        progress.report("measure", 1.0);
        return out;
    }
    tables();
    const Neighbours nb = find_neighbours(spheres, progress);
    // A ball without a power cell (inside the others, or a copy of a kept ball) adds nothing.
    const std::vector<char>& buried = nb.hidden;
    const Vec3 ref = 0.5 * (spheres.centers.colwise().minCoeff() + spheres.centers.colwise().maxCoeff()).transpose();
    tbb::enumerable_thread_specific<Scratch> scratch;
    Sums total;
    const std::size_t chunk = 16384;
    for (std::size_t begin = 0; begin < n; begin += chunk) {
        progress.report("measure", 0.3 + 0.7 * double(begin) / double(n));
        const Sums part = tbb::parallel_deterministic_reduce(
            tbb::blocked_range<std::size_t>(begin, std::min(n, begin + chunk), 64), Sums{},
            [&](const tbb::blocked_range<std::size_t>& range, Sums acc) {
                auto& w = scratch.local();
                std::array<double, kMono> M;
                for (std::size_t i = range.begin(); i != range.end(); ++i) {
                    if (buried[i] || !exposed_moments(spheres, i, nb, buried, w, M)) continue;
                    const Vec3 c = spheres.centers.row(Eigen::Index(i)).transpose() - ref;
                    const double r = spheres.radii[Eigen::Index(i)], r2 = r * r;
                    const Powers P(c, r);
                    acc.area += r2 * M[0];
                    for (int k = 0; k < 3; ++k) {
                        std::array<int, 3> e1{0, 0, 0}, e2{0, 0, 0}, e3{0, 0, 0};
                        e1[k] = 1, e2[k] = 2, e3[k] = 3;
                        acc.volume += r2 / 3 * moment(M, P, e1, k);
                        acc.s[k] += r2 / 2 * moment(M, P, e2, k);
                        acc.q[k][k] += r2 / 3 * moment(M, P, e3, k);
                        for (int j = 0; j < 3; ++j) {
                            if (j == k) continue;
                            std::array<int, 3> e{0, 0, 0};
                            e[j] = 1, e[k] = 2;
                            acc.q[j][k] += r2 / 4 * moment(M, P, e, k);  // half of each symmetric pair
                        }
                    }
                }
                return acc;
            },
            [](Sums a, const Sums& b) {
                a.add(b);
                return a;
            });
        total.add(part);
    }
    out.volume = total.volume;
    out.area = total.area;
    if (out.volume > 0) {
        const Vec3 g = Vec3(total.s[0], total.s[1], total.s[2]) / out.volume;
        Eigen::Matrix3d C;
        for (int a = 0; a < 3; ++a)
            for (int b = 0; b < 3; ++b)
                C(a, b) = (a == b ? total.q[a][a] : total.q[a][b] + total.q[b][a]) - out.volume * g[a] * g[b];
        out.centroid = ref + g;
        out.inertia = C.trace() * Eigen::Matrix3d::Identity() - C;
    }
    progress.report("measure", 1.0);
    return out;
}

}  // namespace uos
