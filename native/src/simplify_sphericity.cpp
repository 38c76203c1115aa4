#include "uos/simplify_sphericity.h"

#include <CGAL/Fuzzy_sphere.h>
#include <CGAL/Kd_tree.h>
#include <CGAL/Min_sphere_of_spheres_d.h>
#include <CGAL/Min_sphere_of_spheres_d_traits_3.h>
#include <CGAL/Search_traits_3.h>
#include <CGAL/Search_traits_adapter.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/property_map.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "uos/error.h"

namespace uos {
namespace {

using K = CGAL::Simple_cartesian<double>;
using Point = K::Point_3;
using MinTraits = CGAL::Min_sphere_of_spheres_d_traits_3<K, double, CGAL::Tag_true>;
using MinSphere = CGAL::Min_sphere_of_spheres_d<MinTraits>;
using Ball = MinTraits::Sphere;
using PointMap = CGAL::Pointer_property_map<Point>::type;
using KdTraits = CGAL::Search_traits_adapter<std::size_t, PointMap, CGAL::Search_traits_3<K>>;
using KdTree = CGAL::Kd_tree<KdTraits>;
using Fuzzy = CGAL::Fuzzy_sphere<KdTraits>;

struct Enclosing {
    Vec3 center;
    double radius;
    std::vector<std::size_t> support;  ///< indices (into the member list) of the support spheres
};

Enclosing enclose(const std::vector<Ball>& balls) {
    MinSphere ms(balls.begin(), balls.end());
    Enclosing e;
    auto c = ms.center_cartesian_begin();
    e.center = Vec3(c[0], c[1], c[2]);
    e.radius = ms.radius();
    for (auto it = ms.support_begin(); it != ms.support_end(); ++it)
        for (std::size_t k = 0; k < balls.size(); ++k)
            if (balls[k].first == (*it).first && balls[k].second == (*it).second) {
                e.support.push_back(k);
                break;
            }
    return e;
}

}  // namespace

ClusterResult cluster_by_sphericity(const SphereSet& spheres, double sigma, const Progress& progress) {
    if (!(sigma > 0.0 && sigma <= 1.0))
        throw Error("sphericity must be in (0, 1], got " + std::to_string(sigma));
    const std::size_t n = spheres.size();
    ClusterResult result;
    result.sigma = sigma;
    result.cluster.assign(n, 0);
    if (n == 0) return result;
    for (std::size_t i = 0; i < n; ++i)
        if (!(spheres.radii[Eigen::Index(i)] > 0) || !spheres.centers.row(Eigen::Index(i)).allFinite())
            throw Error("sphere " + std::to_string(i) + " has a non-positive radius or a non-finite value");

    std::vector<Point> points(n);
    for (std::size_t i = 0; i < n; ++i) {
        const auto r = spheres.centers.row(Eigen::Index(i));
        points[i] = Point(r(0), r(1), r(2));
    }
    std::vector<std::size_t> ids(n);
    std::iota(ids.begin(), ids.end(), std::size_t(0));
    KdTree tree(ids.begin(), ids.end(), KdTree::Splitter(), KdTraits(PointMap(points.data())));
    tree.build();

    // Largest first; ties by index so the result is deterministic.
    std::vector<std::size_t> order(n);
    std::iota(order.begin(), order.end(), std::size_t(0));
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
        return spheres.radii[Eigen::Index(a)] > spheres.radii[Eigen::Index(b)];
    });
    std::vector<char> clustered(n, 0);
    std::vector<Vec3> centers;
    std::vector<double> radii;
    std::vector<std::size_t> found, members, inner;
    std::vector<Ball> balls;
    const double grow = 2.0 / sigma - 1.0;
    std::size_t done = 0, next_report = 0;

    for (std::size_t a : order) {
        if (clustered[a]) continue;
        const double ra = spheres.radii[Eigen::Index(a)];
        const double rb = ra * grow;
        found.clear();
        tree.search(std::back_inserter(found), Fuzzy(points[a], rb, 0.0, KdTraits(PointMap(points.data()))));
        // Members inside a never change the enclosing sphere (a is enclosed anyway), so only
        // the others take part in Min_sphere_of_spheres_d and in the removal of supports.
        inner.clear();
        members.clear();
        members.push_back(a);
        for (std::size_t i : found) {
            if (i == a || clustered[i]) continue;
            const double dist = std::sqrt(CGAL::squared_distance(points[i], points[a]));
            const double ri = spheres.radii[Eigen::Index(i)];
            if (dist + ri <= ra) inner.push_back(i);
            else if (dist + ri <= rb) members.push_back(i);
        }
        auto ball = [&](std::size_t i) { return Ball(points[i], spheres.radii[Eigen::Index(i)]); };
        balls.clear();
        for (std::size_t i : members) balls.push_back(ball(i));
        Enclosing c = enclose(balls);
        while (ra < sigma * c.radius && members.size() > 1) {
            // Drop the support sphere (other than a, at position 0) whose removal raises
            // the sphericity most, i.e. leaves the smallest enclosing sphere.
            std::size_t best = 0;
            Enclosing best_c{};
            best_c.radius = std::numeric_limits<double>::infinity();
            for (std::size_t k : c.support) {
                if (k == 0) continue;
                std::vector<Ball> trial;
                trial.reserve(balls.size() - 1);
                for (std::size_t m = 0; m < balls.size(); ++m)
                    if (m != k) trial.push_back(balls[m]);
                Enclosing e = enclose(trial);
                if (e.radius < best_c.radius) {
                    best_c = std::move(e);
                    best = k;
                }
            }
            if (best == 0) break;  // only a supports c, so r_c = r_a: cannot happen here
            members.erase(members.begin() + std::ptrdiff_t(best));
            balls.erase(balls.begin() + std::ptrdiff_t(best));
            // best_c was computed with the member positions after `best`; they shift by one.
            for (auto& s : best_c.support)
                if (s >= best) --s;
            c = std::move(best_c);
        }
        members.insert(members.end(), inner.begin(), inner.end());
        const std::uint32_t id = static_cast<std::uint32_t>(radii.size());
        for (std::size_t i : members) {
            clustered[i] = 1;
            result.cluster[i] = id;
        }
        centers.push_back(c.center);
        radii.push_back(std::max(c.radius, ra));
        done += members.size();
        if (done >= next_report) {
            progress.report("cluster", double(done) / double(n));
            next_report = done + n / 100 + 1;
        }
    }
    result.spheres = make_sphere_set(centers, radii);
    result.added_error_bound = 2.0 * spheres.radii.maxCoeff() * (1.0 - sigma) / sigma;
    progress.report("cluster", 1.0);
    return result;
}

}  // namespace uos
