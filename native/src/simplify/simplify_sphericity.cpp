#include "uos/simplify/simplify_sphericity.h"

#include <CGAL/Fuzzy_sphere.h>
#include <CGAL/Kd_tree.h>
#include <CGAL/Min_sphere_of_spheres_d.h>
#include <CGAL/Search_traits_3.h>
#include <CGAL/Search_traits_adapter.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/property_map.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <numeric>

#include "uos/core/error.h"

namespace uos {
namespace {

using K = CGAL::Simple_cartesian<double>;
using Point = K::Point_3;
using PointMap = CGAL::Pointer_property_map<Point>::type;
using KdTraits = CGAL::Search_traits_adapter<std::size_t, PointMap, CGAL::Search_traits_3<K>>;
using KdTree = CGAL::Kd_tree<KdTraits>;
using Fuzzy = CGAL::Fuzzy_sphere<KdTraits>;

/// Min_sphere_of_spheres_d traits whose spheres are indices into the input arrays, so the
/// support spheres come back as indices.
struct IndexedBallTraits {
    const double* coords = nullptr;  ///< x, y, z of sphere i at 3 i
    const double* radii = nullptr;
    using FT = double;
    using Use_square_roots = CGAL::Tag_true;
    using Algorithm = CGAL::Default_algorithm;
    using Sphere = std::size_t;
    using Cartesian_const_iterator = const double*;
    static constexpr int D = 3;
    FT radius(const Sphere& s) const { return radii[s]; }
    Cartesian_const_iterator center_cartesian_begin(const Sphere& s) const {
        return coords + 3 * s;
    }
};
using MinSphere = CGAL::Min_sphere_of_spheres_d<IndexedBallTraits>;

struct Enclosing {
    Vec3 center = Vec3::Zero();
    double radius = 0.0;
    std::vector<std::size_t> support;  ///< input indices
};

/// Trials start from at most this many recent outside members (nearest the boundary).
constexpr std::size_t kFrontier = 32;

/// The clustering of one input; the working arrays are reused across clusters.
class Clusterer {
public:
    explicit Clusterer(const SphereSet& spheres) : n_(spheres.size()) {
        points_.resize(n_);
        radii_.resize(n_);
        coords_.resize(3 * n_);
        for (std::size_t i = 0; i < n_; ++i) {
            const auto r = spheres.centers.row(Eigen::Index(i));
            points_[i] = Point(r(0), r(1), r(2));
            for (int d = 0; d < 3; ++d) coords_[3 * i + std::size_t(d)] = r(d);
            radii_[i] = spheres.radii[Eigen::Index(i)];
        }
        traits_.coords = coords_.data();
        traits_.radii = radii_.data();
        std::vector<std::size_t> ids(n_);
        std::iota(ids.begin(), ids.end(), std::size_t(0));
        tree_ = std::make_unique<KdTree>(ids.begin(), ids.end(), KdTree::Splitter(),
                                         KdTraits(PointMap(points_.data())));
        tree_->build();
        rmin_ = n_ > 0 ? *std::min_element(radii_.begin(), radii_.end()) : 0.0;
        order_.resize(n_);
        std::iota(order_.begin(), order_.end(), std::size_t(0));
        std::stable_sort(order_.begin(), order_.end(),
                         [&](std::size_t a, std::size_t b) { return radii_[a] > radii_[b]; });
    }

    /// Cluster with sphericity sigma_of(r_a) for the cluster started by a sphere of radius r_a.
    ClusterResult run(const std::function<double(double)>& sigma_of, const Progress& progress) {
        ClusterResult result;
        result.cluster.assign(n_, 0);
        result.sigma = 1.0;
        std::vector<char> clustered(n_, 0);
        std::vector<Vec3> centers;
        std::vector<double> radii;
        std::vector<std::size_t> found, inner, start, hot;
        std::size_t done = 0, next_report = 0;
        for (std::size_t a : order_) {
            if (clustered[a]) continue;
            const double ra = radii_[a];
            const double sigma = sigma_of(ra);
            result.sigma = std::min(result.sigma, sigma);
            const double rb = ra * (2.0 / sigma - 1.0);
            found.clear();
            // A candidate i needs |c_i - c_a| + r_i <= r_b, so |c_i - c_a| <= r_b - r_min
            // (with a rounding allowance): at sigma near 1 that is far smaller than r_b, and
            // a crowd of nearly equal spheres is not scanned once per sphere.
            const double slack = 1e-14 * (rb + std::abs(points_[a].x()) + std::abs(points_[a].y()) + std::abs(points_[a].z()));
            const double within = std::min(rb, std::max(0.0, rb - rmin_) + slack);
            tree_->search(std::back_inserter(found), Fuzzy(points_[a], within, 0.0, KdTraits(PointMap(points_.data()))));
            // Members inside a never change the enclosing sphere (a is enclosed anyway), so
            // only the others take part in the enclosing sphere and in the removal of supports.
            inner.clear();
            members_.clear();
            for (std::size_t i : found) {
                if (i == a || clustered[i]) continue;
                const double reach = std::sqrt(CGAL::squared_distance(points_[i], points_[a])) + radii_[i];
                if (reach <= ra) inner.push_back(i);
                else if (reach <= rb) members_.push_back(i);
            }
            load_members(a);
            std::vector<std::size_t> all{a};
            all.insert(all.end(), members_.begin(), members_.end());
            Enclosing c = enclose(a, std::move(all), std::size_t(-1));
            hot.clear();
            frontier_.clear();
            while (ra < sigma * c.radius) {
                // Drop the support sphere (other than a) whose removal raises the sphericity
                // most, i.e. leaves the smallest enclosing sphere. Each trial starts from the
                // other supports and the supports of the previous round's trials.
                Enclosing best;
                best.radius = std::numeric_limits<double>::infinity();
                std::size_t drop = std::size_t(-1);
                std::vector<std::size_t> next_hot;
                for (std::size_t k : c.support) {
                    if (k == a) continue;
                    start.clear();
                    for (std::size_t s : c.support)
                        if (s != k) start.push_back(s);
                    for (std::size_t h : hot)
                        if (h != k && std::find(start.begin(), start.end(), h) == start.end()) start.push_back(h);
                    for (std::size_t h : frontier_)
                        if (h != k) start.push_back(h);
                    Enclosing e = enclose(a, start, k);
                    next_hot.insert(next_hot.end(), e.support.begin(), e.support.end());
                    if (e.radius < best.radius || (e.radius == best.radius && k < drop)) {
                        best = std::move(e);
                        drop = k;
                    }
                }
                if (drop == std::size_t(-1)) break;  // only a supports c, so r_c = r_a: cannot happen
                remove_member(drop);
                frontier_.erase(std::remove(frontier_.begin(), frontier_.end(), drop), frontier_.end());
                std::sort(frontier_.begin(), frontier_.end());
                frontier_.erase(std::unique(frontier_.begin(), frontier_.end()), frontier_.end());
                if (frontier_.size() > kFrontier) {
                    // Keep the members nearest the boundary of the new enclosing sphere.
                    const Point cn(best.center.x(), best.center.y(), best.center.z());
                    std::vector<std::pair<double, std::size_t>> slack;
                    for (std::size_t i : frontier_)
                        slack.push_back({best.radius - std::sqrt(CGAL::squared_distance(cn, points_[i])) - radii_[i], i});
                    std::nth_element(slack.begin(), slack.begin() + std::ptrdiff_t(kFrontier), slack.end());
                    frontier_.clear();
                    for (std::size_t k = 0; k < kFrontier; ++k) frontier_.push_back(slack[k].second);
                    std::sort(frontier_.begin(), frontier_.end());
                }
                next_hot.erase(std::remove(next_hot.begin(), next_hot.end(), drop), next_hot.end());
                hot = std::move(next_hot);
                c = std::move(best);
            }
            const std::uint32_t id = static_cast<std::uint32_t>(radii.size());
            auto take = [&](std::size_t i) {
                clustered[i] = 1;
                result.cluster[i] = id;
                ++done;
            };
            take(a);
            for (std::size_t i : inner) take(i);
            for (std::size_t i : members_) take(i);
            centers.push_back(c.center);
            radii.push_back(std::max(c.radius, ra));
            if (done >= next_report) {
                progress.report("cluster", double(done) / double(n_));
                next_report = done + n_ / 100 + 1;
            }
        }
        result.spheres = make_sphere_set(centers, radii);
        progress.report("cluster", 1.0);
        return result;
    }

private:
    /// Copy the members into float arrays relative to a's centre for the screening scans.
    void load_members(std::size_t a) {
        const std::size_t m = members_.size();
        origin_ = Vec3(points_[a].x(), points_[a].y(), points_[a].z());
        mx_.resize(m);
        my_.resize(m);
        mz_.resize(m);
        mr_.resize(m);
        for (std::size_t k = 0; k < m; ++k) {
            const std::size_t i = members_[k];
            mx_[k] = float(points_[i].x() - origin_.x());
            my_[k] = float(points_[i].y() - origin_.y());
            mz_[k] = float(points_[i].z() - origin_.z());
            mr_[k] = float(radii_[i]);
        }
    }

    void remove_member(std::size_t index) {
        const auto k = std::size_t(std::find(members_.begin(), members_.end(), index) - members_.begin());
        const std::size_t last = members_.size() - 1;
        members_[k] = members_[last];
        mx_[k] = mx_[last];
        my_[k] = my_[last];
        mz_[k] = mz_[last];
        mr_[k] = mr_[last];
        members_.pop_back();
        mx_.pop_back();
        my_.pop_back();
        mz_.pop_back();
        mr_.pop_back();
    }

    /// Smallest sphere enclosing a and the members except @p skip, by a working set:
    /// Min_sphere_of_spheres_d of a few spheres, grown by the members outside it until
    /// none is. A float scan (vectorised, with a margin far above float rounding) screens
    /// the members; those it flags are checked in double. Exact to rounding: the result
    /// encloses every member.
    Enclosing enclose(std::size_t a, std::vector<std::size_t> work, std::size_t skip) {
        const double ra = radii_[a];
        // Rounding allowance: far above double rounding of the coordinates (1e-16 |c|), and
        // small beside the spheres even far from the origin (1e-10 |c| was 1e-3 at 1e7).
        const double tol = 1e-10 * ra + 1e-13 * origin_.norm();
        if (std::find(work.begin(), work.end(), a) == work.end()) work.push_back(a);
        std::vector<std::pair<double, std::size_t>> outside;
        const std::size_t m = members_.size();
        flags_.resize(m);
        for (;;) {
            MinSphere ms(work.begin(), work.end(), traits_);
            Enclosing e;
            auto cc = ms.center_cartesian_begin();
            e.center = Vec3(cc[0], cc[1], cc[2]);
            e.radius = ms.radius();
            const float ex = float(e.center.x() - origin_.x()), ey = float(e.center.y() - origin_.y()),
                        ez = float(e.center.z() - origin_.z());
            const float er = float(e.radius * (1.0 - 1e-5));  // screen generously
            const float* px = mx_.data();
            const float* py = my_.data();
            const float* pz = mz_.data();
            const float* pr = mr_.data();
            unsigned char* fl = flags_.data();
            unsigned any = 0;
            for (std::size_t k = 0; k < m; ++k) {
                const float dx = px[k] - ex, dy = py[k] - ey, dz = pz[k] - ez;
                const float room = er - pr[k];
                const unsigned f = (room < 0.0f) | (dx * dx + dy * dy + dz * dz > room * room);
                fl[k] = static_cast<unsigned char>(f);
                any |= f;
            }
            outside.clear();
            if (any) {
                const Point center(e.center.x(), e.center.y(), e.center.z());
                for (std::size_t k = 0; k < m; ++k) {
                    if ((k & 7) == 0 && k + 8 <= m) {  // skip 8 unflagged members at a time
                        std::uint64_t word;
                        std::memcpy(&word, fl + k, 8);
                        if (word == 0) {
                            k += 7;
                            continue;
                        }
                    }
                    if (!fl[k]) continue;
                    const std::size_t i = members_[k];
                    if (i == skip) continue;
                    const double excess = std::sqrt(CGAL::squared_distance(center, points_[i])) + radii_[i] - e.radius;
                    if (excess > tol) outside.push_back({excess, i});
                }
            }
            std::size_t added = 0;
            if (!outside.empty()) {
                // Add the few farthest-out members; the others are usually inside the next
                // sphere. One already in the working set is outside only by rounding.
                const std::size_t take = std::min<std::size_t>(outside.size(), 8);
                std::nth_element(outside.begin(), outside.begin() + std::ptrdiff_t(take - 1), outside.end(),
                                 [](const auto& x, const auto& y) { return x.first > y.first; });
                for (std::size_t k = 0; k < take; ++k) {
                    if (std::find(work.begin(), work.end(), outside[k].second) != work.end()) continue;
                    work.push_back(outside[k].second);
                    frontier_.push_back(outside[k].second);
                    ++added;
                }
            }
            if (added == 0) {
                for (auto it = ms.support_begin(); it != ms.support_end(); ++it) e.support.push_back(*it);
                return e;
            }
        }
    }

    std::size_t n_;
    std::vector<Point> points_;
    std::vector<double> radii_;
    std::vector<double> coords_;
    IndexedBallTraits traits_;
    std::unique_ptr<KdTree> tree_;
    std::vector<std::size_t> order_;
    std::vector<std::size_t> members_;  ///< candidates of the current cluster (input indices)
    std::vector<float> mx_, my_, mz_, mr_;
    std::vector<unsigned char> flags_;
    std::vector<std::size_t> frontier_;  ///< members that were once outside a trial sphere
    double rmin_ = 0.0;                  ///< the smallest radius
    Vec3 origin_ = Vec3::Zero();
};


/// Cluster @p spheres with one sphere per distinct centre (merge_concentric: the Kd-tree
/// recursed once per repeated point, so 100,000 identical spheres overflowed the stack, and
/// the smaller of concentric spheres lies inside the larger, so it joins the larger's
/// cluster), then give every input sphere its representative's cluster.
ClusterResult cluster_distinct(const SphereSet& spheres, const std::function<double(double)>& sigma_of,
                               const Progress& progress) {
    std::vector<std::uint32_t> representative;
    const SphereSet distinct = merge_concentric(spheres, &representative);
    Clusterer clusterer(distinct);
    ClusterResult r = clusterer.run(sigma_of, progress);
    std::vector<std::uint32_t> cluster(spheres.size());
    for (std::size_t i = 0; i < spheres.size(); ++i) cluster[i] = r.cluster[representative[i]];
    r.cluster = std::move(cluster);
    return r;
}

}  // namespace

ClusterResult cluster_by_sphericity(const SphereSet& spheres, double sigma, const Progress& progress) {
    if (!(sigma > 0.0 && sigma <= 1.0))
        throw Error("sphericity must be in (0, 1], got " + std::to_string(sigma));
    validate_spheres(spheres, "clustering");
    if (spheres.empty()) {
        ClusterResult r;
        r.sigma = sigma;
        return r;
    }
    ClusterResult r = cluster_distinct(spheres, [sigma](double) { return sigma; }, progress);
    r.sigma = sigma;
    r.added_error_bound = 2.0 * spheres.radii.maxCoeff() * (1.0 - sigma) / sigma;
    return r;
}

ClusterResult cluster_by_tolerance(const SphereSet& spheres, double tolerance, const Progress& progress) {
    if (!(tolerance >= 0.0 && std::isfinite(tolerance)))
        throw Error("tolerance must be a finite value >= 0, got " + std::to_string(tolerance));
    validate_spheres(spheres, "clustering");
    ClusterResult r;
    if (!spheres.empty()) {
        // 2 r_a (1 - s) / s = tolerance: each cluster sphere stays within the tolerance of a.
        r = cluster_distinct(spheres, [tolerance](double ra) { return 2.0 * ra / (2.0 * ra + tolerance); }, progress);
    }
    r.added_error_bound = tolerance;
    return r;
}

}  // namespace uos
