// Redundant spheres (thesis 4.2.3) through the power diagram.
//
// Power of a point x with respect to sphere i: pow_i(x) = |x - c_i|^2 - r_i^2 (< 0 inside
// the ball). The power cell of i is {x : pow_i(x) <= pow_j(x) for every j}; the cells of the
// spheres present in the regular triangulation tile space, a hidden sphere has an empty
// cell, and the cell of a present vertex is bounded by the planes of its RT neighbours
// only. Sphere i is redundant when its ball does not meet its cell.
//
// Why removing every redundant sphere at once keeps the union: let x lie in the ball of
// any sphere i. Among the spheres present in the triangulation take j with the smallest
// pow_j(x); hidden spheres never have a smaller power anywhere, so x lies in the cell of j,
// and pow_j(x) <= pow_i(x) <= 0, so x lies in the ball of j. The ball of j thus meets the
// cell of j: j is not redundant and is kept, and x stays in the union. (Of identical
// spheres only the lowest index enters the triangulation; the others are reported.)
// Every floating-point tolerance below leans towards "not redundant", so rounding can
// only keep a sphere that an exact computation would have removed, never the converse.
//
// The criterion is sufficient, not necessary, for lying inside the union of the others: a
// ball covered by several others can still meet its own cell (e.g. a ball whose centre
// lies in its cell but is covered by six balls around it); such a sphere is kept.
#include "uos/simplify/redundant_spheres.h"

#include <CGAL/Spatial_sort_traits_adapter_3.h>
#include <CGAL/property_map.h>
#include <CGAL/spatial_sort.h>
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <memory>
#include <numeric>
#include <tuple>

#include "core/indexed_regular_triangulation.h"
#include "uos/core/error.h"

namespace uos {
namespace {

using power::K;
using power::Point;
using power::Regular;
using power::WPoint;
using VertexHandle = Regular::Vertex_handle;

/// Relative slack of the floating-point tests (always towards "not redundant").
constexpr double kSlack = 1e-10;

/// One face plane of a power cell in coordinates centred on c_i: n . y <= h, with
/// n = c_j - c_i and h = (|n|^2 + r_i^2 - r_j^2) / 2.
struct Plane {
    Vec3 n;
    double h;
    double tol;  ///< rounding allowance of n . y - h for |y| about r_i
};

Plane make_plane(const Vec3& ci, double ri, const Vec3& cj, double rj) {
    Plane p;
    p.n = cj - ci;
    const double nn = p.n.squaredNorm();
    p.h = 0.5 * (nn + ri * ri - rj * rj);
    p.tol = kSlack * (nn + ri * ri + rj * rj + std::sqrt(nn) * ri);
    return p;
}

bool feasible(const std::vector<Plane>& planes, const Vec3& y) {
    for (const Plane& p : planes)
        if (p.n.dot(y) > p.h + p.tol) return false;
    return true;
}

/// Slow path: does the ball |y| <= r meet the polyhedron {n_j . y <= h_j}? Called when the
/// origin (the centre) is outside the polyhedron and no vertex of the polyhedron lies in
/// the ball, so the point of the polyhedron closest to the origin, if within r, lies in
/// the relative interior of a 2-face (it is then the projection of the origin onto that
/// face's plane) or of an edge (the projection onto the line where two of the planes
/// through it meet). Only planes within r of the origin can carry it. Every such
/// projection that lies in the polyhedron and in the ball proves that they meet; the
/// closest point is among the candidates, so finding none proves they do not.
bool ball_meets_cell_slow(const std::vector<Plane>& planes, double r, std::vector<std::size_t>& near) {
    const double r2 = r * r * (1 + kSlack);
    near.clear();
    for (std::size_t j = 0; j < planes.size(); ++j) {
        const Plane& p = planes[j];
        const double nn = p.n.squaredNorm();
        if (nn == 0) {
            if (p.h < -p.tol) return false;  // concentric and larger: the cell is empty
            continue;
        }
        if (p.h * p.h > r2 * nn) {  // the plane is farther than r from the centre
            // With h < 0 the whole cell lies beyond it (n . y <= h < 0 gives |y| > r).
            if (p.h < -p.tol) return false;
            continue;
        }
        near.push_back(j);
        const Vec3 y = (p.h / nn) * p.n;
        if (feasible(planes, y)) return true;  // |y| <= r by the test above
    }
    for (std::size_t a = 0; a < near.size(); ++a) {
        const Plane& p = planes[near[a]];
        const double pp = p.n.squaredNorm();
        for (std::size_t b = a + 1; b < near.size(); ++b) {
            const Plane& q = planes[near[b]];
            const double qq = q.n.squaredNorm(), pq = p.n.dot(q.n);
            const double det = pp * qq - pq * pq;  // |n_p x n_q|^2
            if (!(det > 1e-20 * pp * qq)) continue;  // parallel planes meet in no line
            // y = s n_p + t n_q with n_p . y = h_p, n_q . y = h_q.
            const double s = (p.h * qq - q.h * pq) / det, t = (q.h * pp - p.h * pq) / det;
            const Vec3 y = s * p.n + t * q.n;
            if (y.squaredNorm() <= r2 && feasible(planes, y)) return true;
        }
    }
    return false;
}

void check_input(const SphereSet& spheres) {
    validate_spheres(spheres, "redundant");
    if (spheres.size() >= std::numeric_limits<std::uint32_t>::max())
        throw Error("redundant: too many spheres (" + std::to_string(spheres.size()) + ")");
}

/// A flag per input sphere, written from several threads.
using Flags = std::unique_ptr<std::atomic<std::uint8_t>[]>;

Flags make_flags(std::size_t n) {
    Flags f(new std::atomic<std::uint8_t>[n]);
    for (std::size_t i = 0; i < n; ++i) f[i].store(0, std::memory_order_relaxed);
    return f;
}

/// Runs body(k) for k in [0, n) in parallel, in a few batches with a progress report
/// (from this thread) after each.
template <class Body>
void parallel_with_progress(std::size_t n, const Progress& progress, const Body& body) {
    const std::size_t batches = std::min<std::size_t>(16, std::max<std::size_t>(1, n / 4096));
    for (std::size_t b = 0; b < batches; ++b) {
        const std::size_t lo = n * b / batches, hi = n * (b + 1) / batches;
        tbb::parallel_for(tbb::blocked_range<std::size_t>(lo, hi, 1024), [&](const auto& range) {
            for (std::size_t k = range.begin(); k != range.end(); ++k) body(k);
        });
        progress.report("redundant", double(b + 1) / double(batches));
    }
}

Vec3 center_of(const SphereSet& s, std::size_t i) { return s.centers.row(Eigen::Index(i)).transpose(); }
double radius_of(const SphereSet& s, std::size_t i) { return s.radii[Eigen::Index(i)]; }

/// The spheres that enter the triangulation: of identical spheres the lowest index.
std::vector<std::size_t> distinct_spheres(const SphereSet& spheres) {
    const std::size_t n = spheres.size();
    std::vector<std::size_t> order(n);
    std::iota(order.begin(), order.end(), std::size_t(0));
    auto key = [&](std::size_t i) {
        const auto c = spheres.centers.row(Eigen::Index(i));
        return std::make_tuple(c(0), c(1), c(2), radius_of(spheres, i), i);
    };
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return key(a) < key(b); });
    std::vector<std::size_t> distinct;
    distinct.reserve(n);
    for (std::size_t k = 0; k < n; ++k) {
        const std::size_t i = order[k];
        if (k > 0) {
            const std::size_t p = order[k - 1];
            if (spheres.centers.row(Eigen::Index(i)) == spheres.centers.row(Eigen::Index(p)) &&
                radius_of(spheres, i) == radius_of(spheres, p))
                continue;
        }
        distinct.push_back(i);
    }
    return distinct;
}

/// The regular triangulation of the @p distinct spheres (vertex info: the sphere's index),
/// inserted in spatial order (what CGAL's range insert does), point by point so that
/// progress can be reported and cancellation honoured. (CGAL's parallel insertion was
/// slower and erratic on two busy cores.)
void triangulate(const SphereSet& spheres, std::vector<std::size_t> distinct, Regular& rt, const Progress& progress) {
    std::vector<Point> points(spheres.size());
    for (std::size_t i = 0; i < spheres.size(); ++i) {
        const auto c = spheres.centers.row(Eigen::Index(i));
        points[i] = Point(c(0), c(1), c(2));
    }
    using PointMap = CGAL::Pointer_property_map<Point>::type;
    CGAL::spatial_sort(distinct.begin(), distinct.end(),
                       CGAL::Spatial_sort_traits_adapter_3<K, PointMap>(PointMap(points.data())));
    Regular::Cell_handle hint;
    const std::size_t step = distinct.size() / 32 + 1;
    for (std::size_t k = 0; k < distinct.size(); ++k) {
        const std::size_t i = distinct[k];
        const double r = radius_of(spheres, i);
        const VertexHandle v = rt.insert(WPoint(points[i], r * r), hint);
        if (v != VertexHandle()) {
            v->info() = static_cast<std::uint32_t>(i);
            hint = v->cell();
        }
        if ((k + 1) % step == 0) progress.report("redundant", double(k + 1) / double(distinct.size()));
    }
}

/// What the tests find out about each input sphere (written from several threads).
struct CellFlags {
    explicit CellFlags(std::size_t n) : present(make_flags(n)), outside(make_flags(n)), meets(make_flags(n)) {}
    Flags present;  ///< in the triangulation
    Flags outside;  ///< the centre lies outside its own cell
    Flags meets;    ///< the ball meets the cell (the sphere is kept)
    static void set(const Flags& f, std::uint32_t i) { f[i].store(1, std::memory_order_relaxed); }
    static bool get(const Flags& f, std::uint32_t i) { return f[i].load(std::memory_order_relaxed) != 0; }
    /// Outside its cell and not yet known to meet it: still undecided.
    bool undecided(std::uint32_t i) const { return get(outside, i) && !get(meets, i); }
};

/// Fast path 1: c_i is in its cell iff h >= 0 for every RT edge (i, j); every finite edge
/// is an edge of a finite cell, so the finite cells visit them all.
void mark_centres_outside_their_cells(const SphereSet& spheres, const std::vector<Regular::Cell_handle>& cells,
                                      CellFlags& flags, const Progress& progress) {
    parallel_with_progress(cells.size(), progress, [&](std::size_t k) {
        const auto c = cells[k];
        for (int a = 0; a < 4; ++a)
            for (int b = a + 1; b < 4; ++b) {
                const std::uint32_t i = c->vertex(a)->info(), j = c->vertex(b)->info();
                const Plane pij = make_plane(center_of(spheres, i), radius_of(spheres, i), center_of(spheres, j),
                                             radius_of(spheres, j));
                const Plane pji = make_plane(center_of(spheres, j), radius_of(spheres, j), center_of(spheres, i),
                                             radius_of(spheres, i));
                if (pij.h < -pij.tol) CellFlags::set(flags.outside, i);
                if (pji.h < -pji.tol) CellFlags::set(flags.outside, j);
            }
    });
}

/// Fast path 2: a vertex of the cell (the weighted circumcentre of an incident RT cell) in
/// the ball.
void mark_cell_vertices_in_balls(const SphereSet& spheres, const Regular& rt,
                                 const std::vector<Regular::Cell_handle>& cells, CellFlags& flags,
                                 const Progress& progress) {
    const auto circumcentre = rt.geom_traits().construct_weighted_circumcenter_3_object();
    parallel_with_progress(cells.size(), progress, [&](std::size_t k) {
        const auto c = cells[k];
        bool any = false;
        for (int a = 0; a < 4; ++a) any = any || flags.undecided(c->vertex(a)->info());
        if (!any) return;
        const Point w = circumcentre(c->vertex(0)->point(), c->vertex(1)->point(), c->vertex(2)->point(),
                                     c->vertex(3)->point());
        const Vec3 p(w.x(), w.y(), w.z());
        for (int a = 0; a < 4; ++a) {
            const std::uint32_t i = c->vertex(a)->info();
            const double r = radius_of(spheres, i);
            if (flags.undecided(i) && (p - center_of(spheres, i)).squaredNorm() <= r * r * (1 + kSlack))
                CellFlags::set(flags.meets, i);
        }
    });
}

/// The general test for the undecided vertices: the ball against the cell's planes
/// (ball_meets_cell_slow).
void test_undecided_against_planes(const SphereSet& spheres, const Regular& rt,
                                   const std::vector<VertexHandle>& vertices, CellFlags& flags,
                                   const Progress& progress) {
    std::vector<VertexHandle> pending;
    for (const VertexHandle v : vertices)
        if (flags.undecided(v->info())) pending.push_back(v);
    struct Scratch {
        std::vector<VertexHandle> adjacent;
        std::vector<Plane> planes;
        std::vector<std::size_t> near;
    };
    tbb::enumerable_thread_specific<Scratch> scratch;
    parallel_with_progress(pending.size(), progress, [&](std::size_t k) {
        Scratch& s = scratch.local();
        const VertexHandle v = pending[k];
        const std::uint32_t i = v->info();
        s.adjacent.clear();
        rt.adjacent_vertices_threadsafe(v, std::back_inserter(s.adjacent));
        s.planes.clear();
        for (const VertexHandle w : s.adjacent)
            if (!rt.is_infinite(w))
                s.planes.push_back(make_plane(center_of(spheres, i), radius_of(spheres, i), center_of(spheres, w->info()),
                                              radius_of(spheres, w->info())));
        bool in = true;  // the origin (the centre) in the cell
        for (const Plane& p : s.planes) in = in && p.h >= -p.tol;
        if (in || ball_meets_cell_slow(s.planes, radius_of(spheres, i), s.near)) CellFlags::set(flags.meets, i);
    });
}

}  // namespace

std::vector<std::size_t> find_redundant_spheres(const SphereSet& spheres, const Progress& progress) {
    check_input(spheres);
    const std::size_t n = spheres.size();
    progress.report("redundant", 0.0);
    if (n == 0) {
        progress.report("redundant", 1.0);
        return {};
    }
    Regular rt;
    triangulate(spheres, distinct_spheres(spheres), rt, progress.slice(0.0, 0.6));
    std::vector<VertexHandle> vertices;
    vertices.reserve(rt.number_of_vertices());
    for (const VertexHandle v : rt.finite_vertex_handles()) vertices.push_back(v);
    CellFlags flags(n);
    for (const VertexHandle v : vertices) CellFlags::set(flags.present, v->info());
    if (rt.dimension() == 3) {
        std::vector<Regular::Cell_handle> cells;
        cells.reserve(rt.number_of_finite_cells());
        for (const auto c : rt.finite_cell_handles()) cells.push_back(c);
        mark_centres_outside_their_cells(spheres, cells, flags, progress.slice(0.6, 0.7));
        mark_cell_vertices_in_balls(spheres, rt, cells, flags, progress.slice(0.7, 0.85));
    } else {
        // Centres coplanar or collinear (or a single distinct sphere): the cells are prisms
        // or slabs without vertices; every vertex goes through the general test.
        for (const VertexHandle v : vertices) CellFlags::set(flags.outside, v->info());
    }
    test_undecided_against_planes(spheres, rt, vertices, flags, progress.slice(0.85, 0.99));

    std::vector<std::size_t> redundant;
    for (std::size_t i = 0; i < n; ++i) {
        const auto id = static_cast<std::uint32_t>(i);
        // Present vertices whose centre lies in their cell are kept (the ball meets the
        // cell at the centre).
        const bool kept = CellFlags::get(flags.present, id) && (!CellFlags::get(flags.outside, id) ||
                                                                CellFlags::get(flags.meets, id));
        if (!kept) redundant.push_back(i);
    }
    progress.report("redundant", 1.0);
    return redundant;
}

SphereSet remove_redundant_spheres(const SphereSet& spheres, std::vector<std::size_t>* kept,
                                   const Progress& progress) {
    const auto redundant = find_redundant_spheres(spheres, progress);
    std::vector<std::size_t> keep;
    keep.reserve(spheres.size() - redundant.size());
    std::size_t r = 0;
    for (std::size_t i = 0; i < spheres.size(); ++i) {
        if (r < redundant.size() && redundant[r] == i) {
            ++r;
            continue;
        }
        keep.push_back(i);
    }
    SphereSet out;
    out.centers.resize(Eigen::Index(keep.size()), 3);
    out.radii.resize(Eigen::Index(keep.size()));
    for (std::size_t k = 0; k < keep.size(); ++k) {
        out.centers.row(Eigen::Index(k)) = spheres.centers.row(Eigen::Index(keep[k]));
        out.radii[Eigen::Index(k)] = spheres.radii[Eigen::Index(keep[k])];
    }
    if (kept) *kept = std::move(keep);
    return out;
}

}  // namespace uos
