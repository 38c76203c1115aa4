// Power-diagram neighbours: the edges of CGAL's regular triangulation of (c, r^2).
#include "uos/match/internal/power_neighbours.h"


#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "core/indexed_regular_triangulation.h"
#include "uos/core/error.h"

namespace uos {
namespace {

using power::K;
using power::Regular;
using power::WPoint;
using Graph = std::vector<std::vector<std::uint32_t>>;

Vec3 vec(const K::Point_3& p) { return Vec3(p.x(), p.y(), p.z()); }

double power_at(const Vec3& x, const WPoint& p) { return (x - vec(p.point())).squaredNorm() - p.weight(); }

/// The regular triangulation of @p spheres (its vertices carry their sphere's index).
Regular triangulate(const SphereSet& spheres) {
    std::vector<std::pair<WPoint, std::uint32_t>> points;
    points.reserve(spheres.size());
    for (std::size_t i = 0; i < spheres.size(); ++i) {
        const auto c = spheres.centers.row(Eigen::Index(i));
        const double r = spheres.radii[Eigen::Index(i)];
        points.emplace_back(WPoint(K::Point_3(c(0), c(1), c(2)), r * r), std::uint32_t(i));
    }
    // The range insert sorts spatially; with info, duplicates keep one vertex (its info
    // is one of theirs) and hidden points get none.
    return Regular(points.begin(), points.end());
}

/// Distance from the point m of the segment c_i c_j where the powers of i and j agree to
/// the power face shared by i and j (0 when m lies on it), for the finite edge @p e.
///
/// The face is the part of the bisector plane P where no vertex k around the edge (a
/// vertex of a cell or triangle incident to it) has a lower power. With x = m + y, y in P:
/// pow_i(x) <= pow_k(x) is a_k . y <= b_k with a_k = 2 (c_k - c_i) projected onto P and
/// b_k = pow_k(m) - pow_i(m). The nearest point of that convex polygon to m is m itself,
/// or the foot of m on one of its lines, or a corner where two lines meet; only sphere
/// data goes in (no circumcentre of a sliver, which rounding can put anywhere).
double face_distance(const Regular& rt, const Regular::Edge& e, std::vector<Regular::Vertex_handle>& ring,
                     std::vector<std::pair<Vec3, double>>& lines) {
    if (rt.dimension() < 2) return 0.0;
    const auto vi = e.first->vertex(e.second), vj = e.first->vertex(e.third);
    const WPoint& pi = vi->point();
    const WPoint& pj = vj->point();
    const Vec3 ci = vec(pi.point()), cj = vec(pj.point());
    const Vec3 n = cj - ci;
    const double nn = n.squaredNorm();
    if (!(nn > 0)) return 0.0;
    const Vec3 m = ci + (0.5 + (pi.weight() - pj.weight()) / (2.0 * nn)) * n;
    const double pm = power_at(m, pi);
    // The vertices around the edge.
    ring.clear();
    auto add = [&](const Regular::Cell_handle& c) {
        for (int q = 0; q <= rt.dimension(); ++q) {
            const auto v = c->vertex(q);
            if (v != vi && v != vj && !rt.is_infinite(v) && std::find(ring.begin(), ring.end(), v) == ring.end())
                ring.push_back(v);
        }
    };
    if (rt.dimension() == 2) {
        add(e.first);
        add(e.first->neighbor(3 - e.second - e.third));
    } else {
        auto cc = rt.incident_cells(e);
        const auto first = cc;
        do add(cc);
        while (++cc != first);
    }
    const double scale = nn + pi.weight() + pj.weight();
    const double slack = 1e-12 * scale;
    lines.clear();
    bool inside = true;
    for (const auto& v : ring) {
        const Vec3 d = vec(v->point().point()) - ci;
        const Vec3 a = 2.0 * (d - (d.dot(n) / nn) * n);
        const double b = power_at(m, v->point()) - pm;
        inside = inside && b >= -slack;
        lines.push_back({a, b});
    }
    if (inside) return 0.0;
    auto feasible = [&](const Vec3& y) {
        for (const auto& [a, b] : lines)
            if (a.dot(y) > b + slack + 1e-12 * a.norm() * y.norm()) return false;
        return true;
    };
    double best = std::numeric_limits<double>::infinity();
    for (const auto& [a, b] : lines) {
        const double aa = a.squaredNorm();
        if (!(aa > 0) || b >= 0) continue;  // the foot on a line m satisfies lies farther than a corner
        const Vec3 y = (b / aa) * a;
        if (y.squaredNorm() < best * best && feasible(y)) best = y.norm();
    }
    // Corners: y in P with a_k . y = b_k and a_l . y = b_l, in a basis (u, w) of P.
    const Vec3 u = n.unitOrthogonal(), w = n.normalized().cross(u);
    for (std::size_t k = 0; k < lines.size(); ++k)
        for (std::size_t l = k + 1; l < lines.size(); ++l) {
            const auto& [ak, bk] = lines[k];
            const auto& [al, bl] = lines[l];
            const double a11 = ak.dot(u), a12 = ak.dot(w), a21 = al.dot(u), a22 = al.dot(w);
            const double det = a11 * a22 - a12 * a21;
            if (!(std::abs(det) > 1e-14 * ak.norm() * al.norm())) continue;  // parallel lines
            const double s1 = (bk * a22 - a12 * bl) / det, s2 = (a11 * bl - bk * a21) / det;
            const Vec3 y = s1 * u + s2 * w;
            if (y.squaredNorm() < best * best && feasible(y)) best = y.norm();
        }
    return best;  // infinity: no point found (an empty face, up to rounding): not local
}

/// The triangulation's edges between distinct spheres for which @p keep(edge, i, j) holds, as
/// sorted neighbour lists.
template <class Keep>
Graph edges_where(const Regular& rt, std::size_t n, const Keep& keep) {
    Graph out(n);
    for (auto e = rt.finite_edges_begin(); e != rt.finite_edges_end(); ++e) {
        const std::uint32_t i = e->first->vertex(e->second)->info();
        const std::uint32_t j = e->first->vertex(e->third)->info();
        if (i == j || !keep(*e, i, j)) continue;
        out[i].push_back(j);
        out[j].push_back(i);
    }
    for (auto& list : out) {
        std::sort(list.begin(), list.end());
        list.erase(std::unique(list.begin(), list.end()), list.end());
    }
    return out;
}

}  // namespace

std::vector<std::vector<std::uint32_t>> power_neighbours(const SphereSet& spheres) {
    validate_spheres(spheres, "power neighbours");
    const std::size_t n = spheres.size();
    if (n >= std::numeric_limits<std::uint32_t>::max()) throw Error("power neighbours: too many spheres");
    if (n < 2) return Graph(n);
    return edges_where(triangulate(spheres), n, [](const auto&, std::uint32_t, std::uint32_t) { return true; });
}

std::vector<std::vector<std::uint32_t>> local_power_neighbours(const SphereSet& spheres, double reach,
                                                               std::vector<std::vector<double>>* ratio) {
    validate_spheres(spheres, "power neighbours");
    if (!(reach >= 0)) throw Error("power neighbours: the reach must be >= 0");
    const std::size_t n = spheres.size();
    if (n >= std::numeric_limits<std::uint32_t>::max()) throw Error("power neighbours: too many spheres");
    if (ratio) ratio->assign(n, {});
    if (n < 2) return Graph(n);
    const Regular rt = triangulate(spheres);
    std::vector<Regular::Vertex_handle> ring;
    std::vector<std::pair<Vec3, double>> lines;
    return edges_where(rt, n, [&](const auto& edge, std::uint32_t i, std::uint32_t j) {
        const double scale = (spheres.centers.row(i) - spheres.centers.row(j)).norm() + spheres.radii[i] +
                             spheres.radii[j];
        const double x = face_distance(rt, edge, ring, lines) / scale;
        if (ratio) {
            (*ratio)[i].push_back(x);
            (*ratio)[j].push_back(x);
        }
        return x <= reach;
    });
}

}  // namespace uos
