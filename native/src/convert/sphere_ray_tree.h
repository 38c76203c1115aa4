// Private: ray and segment queries against a set of spheres, on CGAL's AABB tree with
// custom traversal traits (closest hit first, pruning boxes behind the best hit).
#pragma once
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/Simple_cartesian.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include "uos/core/sphere_set.h"

namespace uos::detail {

/// A ray o + t u, |u| = 1, for t in [0, t_max].
struct RaySegment {
    Vec3 origin;
    Vec3 direction;
    double t_max = std::numeric_limits<double>::infinity();
};

/// Entry and exit parameters of the ray's line through a sphere; false when it misses.
inline bool line_sphere(const RaySegment& ray, const Vec3& c, double r, double& t_in, double& t_out) {
    const Vec3 oc = c - ray.origin;
    const double b = oc.dot(ray.direction);
    const double disc = r * r - (oc.squaredNorm() - b * b);
    if (!(disc > 0)) return false;
    const double s = std::sqrt(disc);
    t_in = b - s;
    t_out = b + s;
    return true;
}

/// Parameter where the ray enters an axis-aligned box (0 when it starts inside), or +inf
/// when it misses the box within [0, t_max].
inline double box_entry(const RaySegment& ray, const CGAL::Bbox_3& box) {
    double t0 = 0.0, t1 = ray.t_max;
    for (int a = 0; a < 3; ++a) {
        const double o = ray.origin[a], d = ray.direction[a];
        const double lo = box.min(a), hi = box.max(a);
        if (d == 0.0) {
            if (o < lo || o > hi) return std::numeric_limits<double>::infinity();
            continue;
        }
        double ta = (lo - o) / d, tb = (hi - o) / d;
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
        if (t0 > t1) return std::numeric_limits<double>::infinity();
    }
    return t0;
}

/// Spheres indexed by CGAL's AABB tree. Ids are positions in the arrays given.
class SphereRayTree {
    using K = CGAL::Simple_cartesian<double>;

public:
    struct Primitive {
        using Id = std::uint32_t;
        using Point = K::Point_3;
        using Datum = K::Sphere_3;
        Vec3 center;
        double radius = 0;
        Id index = 0;
        Primitive() = default;
        Primitive(const Vec3& c, double r, Id i) : center(c), radius(r), index(i) {}
        template <class Iterator>
        explicit Primitive(Iterator it) : Primitive(*it) {}
        Id id() const { return index; }
        Datum datum() const { return Datum(reference_point(), radius * radius); }
        Point reference_point() const { return Point(center.x(), center.y(), center.z()); }
    };
    using Traits = CGAL::AABB_traits<K, Primitive>;
    using Tree = CGAL::AABB_tree<Traits>;

    SphereRayTree(const std::vector<Vec3>& centers, const std::vector<double>& radii) {
        std::vector<Primitive> prims;
        prims.reserve(centers.size());
        for (std::size_t i = 0; i < centers.size(); ++i)
            prims.emplace_back(centers[i], radii[i], static_cast<std::uint32_t>(i));
        tree_.insert(prims.begin(), prims.end());
        tree_.build();
    }

    std::size_t size() const { return tree_.size(); }

    /// The sphere the ray enters first (entry parameter clamped to 0 for spheres holding the
    /// origin) among those @p skip(id) does not reject; returns (id, t), or (-1, DBL_MAX) for none.
    template <class Skip>
    std::pair<std::int64_t, double> first_hit(const RaySegment& ray, const Skip& skip) const {
        FirstHit<Skip> traits{ray, skip};
        tree_.traversal_with_priority(ray, traits);
        return {traits.best_id, traits.best_t};
    }

    /// Calls @p f(id) for every sphere the segment passes deeper than @p depth inside
    /// (the distance from its centre to the segment is below radius - depth).
    template <class F>
    void crossed(const RaySegment& ray, double depth, const F& f) const {
        Crossed<F> traits{ray, depth, f};
        tree_.traversal(ray, traits);
    }

private:
    template <class Skip>
    struct FirstHit {
        using Priority = double;
        const RaySegment& ray;
        const Skip& skip;
        std::int64_t best_id = -1;
        double best_t = std::numeric_limits<double>::max();  // finite: a missed box (+inf) never ties with it
        bool go_further() const { return true; }
        void intersection(const RaySegment&, const Primitive& p) {
            double t_in, t_out;
            if (!line_sphere(ray, p.center, p.radius, t_in, t_out)) return;
            if (t_out < 0 || t_in > ray.t_max) return;
            const double t = std::max(t_in, 0.0);
            if (t < best_t || (t == best_t && std::int64_t(p.index) < best_id)) {
                if (skip(p.index)) return;
                best_t = t;
                best_id = p.index;
            }
        }
        template <class Node>
        bool do_intersect(const RaySegment&, const Node& n) const { return box_entry(ray, n.bbox()) <= best_t; }  // misses are +inf
        template <class Node>
        std::pair<bool, Priority> do_intersect_with_priority(const RaySegment&, const Node& n) const {
            const double t = box_entry(ray, n.bbox());
            return {t <= best_t, -t};
        }
    };

    template <class F>
    struct Crossed {
        const RaySegment& ray;
        double depth;
        const F& f;
        bool go_further() const { return true; }
        void intersection(const RaySegment&, const Primitive& p) {
            const double reach = p.radius - depth;
            if (!(reach > 0)) return;
            const Vec3 oc = p.center - ray.origin;
            const double t = std::clamp(oc.dot(ray.direction), 0.0, ray.t_max);
            if ((oc - t * ray.direction).squaredNorm() < reach * reach) f(p.index);
        }
        template <class Node>
        bool do_intersect(const RaySegment&, const Node& n) const {
            return box_entry(ray, n.bbox()) < std::numeric_limits<double>::infinity();
        }
    };

    Tree tree_;
};

}  // namespace uos::detail
