#include "uos/convert/internal/scan_verification.h"

#include <CGAL/Fuzzy_sphere.h>
#include <CGAL/Kd_tree.h>
#include <CGAL/Orthogonal_k_neighbor_search.h>
#include <CGAL/Search_traits_3.h>
#include <CGAL/Simple_cartesian.h>
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <string>
#include <utility>

#include "convert/sphere_ray_tree.h"
#include "core/parallel_batches.h"
#include "core/number_text.h"
#include "uos/core/error.h"
#include "uos/convert/ray_cast_sampling.h"
#include "convert/view_ray_budget.h"

namespace uos {
namespace {

using K = CGAL::Simple_cartesian<double>;
using KdTraits = CGAL::Search_traits_3<K>;
using KdTree = CGAL::Kd_tree<KdTraits>;
using NeighbourSearch = CGAL::Orthogonal_k_neighbor_search<KdTraits>;
using FuzzySphere = CGAL::Fuzzy_sphere<KdTraits>;
using detail::RaySegment;
using detail::SphereRayTree;

constexpr std::size_t kMaxRayViews = 64;  // more distinct views than this: rays from view_directions()
constexpr std::size_t kMaxRounds = 100000;

K::Point_3 to_point(const Vec3& p) { return K::Point_3(p.x(), p.y(), p.z()); }

std::string fmt(double x) { return detail::number_text(x); }

/// Refuse more than 50 million view rays (@p views views over a disc of @p radius).
void check_view_ray_count(std::size_t views, double radius, double ray_spacing) {
    const double side = 2.0 * radius / ray_spacing;
    if (double(views) * side * side > 5e7)
        throw Error("view rays " + fmt(ray_spacing) + " apart from " + std::to_string(views) + " views over spheres " +
                    fmt(2 * radius) + " across would be over 50 million rays: "
                    "use fewer views, a larger delta or sight lines");
}

/// What verify_scan_spheres runs, with the defaults resolved.
struct VerificationPlan {
    Verification method = Verification::None;
    bool lines = false, rays = false;
    double spacing = 0, tolerance = 0, delta = 0, ray_spacing = 0;
    std::vector<ScanView> views;
};

VerificationPlan plan_verification(const RangeScan& scan, const VerificationOptions& options) {
    VerificationPlan plan;
    plan.method = options.method;
    if (plan.method == Verification::Auto) plan.method = scan.spacing > 0 ? Verification::Both : Verification::SightLines;
    if (plan.method == Verification::None) return plan;
    plan.spacing = scan.spacing > 0 ? scan.spacing : estimate_point_spacing(scan.points);
    plan.lines = plan.method == Verification::SightLines || plan.method == Verification::Both;
    plan.rays = plan.method == Verification::ViewRays || plan.method == Verification::Both;
    plan.tolerance = options.tolerance > 0 ? options.tolerance : plan.spacing / 20.0;
    plan.delta = options.delta > 0 ? options.delta : 2.0 * plan.spacing;
    plan.ray_spacing = options.ray_spacing > 0 ? options.ray_spacing : scan.spacing > 0 ? scan.spacing : 0.5 * plan.delta;
    if (plan.rays) {
        plan.views = scan.views;
        if (plan.views.empty() || plan.views.size() > kMaxRayViews) {
            plan.views.clear();
            for (const auto& d : view_directions(options.views)) {
                ScanView v;
                v.direction = d;
                plan.views.push_back(v);
            }
        }
    }
    return plan;
}

/// The kept spheres, for the ray tree, and their indices into the Delaunay spheres.
struct KeptSpheres {
    std::vector<Vec3> centers;
    std::vector<double> radii;
    std::vector<std::size_t> index;
};

KeptSpheres kept_spheres(const std::vector<DelaunaySphere>& spheres, const std::vector<std::uint8_t>& inside) {
    KeptSpheres k;
    for (std::size_t i = 0; i < spheres.size(); ++i)
        if (inside[i]) {
            k.centers.push_back(spheres[i].center);
            k.radii.push_back(spheres[i].radius);
            k.index.push_back(i);
        }
    return k;
}

/// Bounding sphere (centre of the box, half its diagonal) of the kept spheres and the points.
void bounds(const KeptSpheres& kept, const std::vector<Vec3>& points, Vec3& center, double& radius) {
    Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    for (std::size_t i = 0; i < kept.centers.size(); ++i) {
        lo = lo.cwiseMin(kept.centers[i] - Vec3::Constant(kept.radii[i]));
        hi = hi.cwiseMax(kept.centers[i] + Vec3::Constant(kept.radii[i]));
    }
    for (const auto& p : points) {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
    }
    center = 0.5 * (lo + hi);
    radius = 0.5 * (hi - lo).norm();
}

using detail::parallel_batches;

/// The rays of one view over the disc of radius @p radius about @p center, @p h apart.
void view_rays(const ScanView& view, std::size_t k, const Vec3& center, double radius, double h,
               std::vector<RaySegment>& rays) {
    const Vec3 w = view.has_position ? Vec3(center - view.position) : Vec3(-view.direction);
    const double distance = view.has_position ? w.norm() : 0.0;
    if (view.has_position && !(distance > 0)) return;  // a scanner at the centre sees nothing to test
    const Vec3 dir = w.normalized();
    const Vec3 helper = std::abs(dir.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
    const Vec3 u = dir.cross(helper).normalized(), v = dir.cross(u);
    const long long side = static_cast<long long>(std::ceil(2.0 * radius / h)) + 1;
    const double su = std::fmod(0.25 + 0.7548776662466927 * double(k), 1.0) * h;
    const double sv = std::fmod(0.25 + 0.5698402909980532 * double(k), 1.0) * h;
    for (long long i = 0; i < side; ++i)
        for (long long j = 0; j < side; ++j) {
            const double x = double(i) * h + su - radius, y = double(j) * h + sv - radius;
            if (x * x + y * y > (radius + h) * (radius + h)) continue;
            RaySegment ray;
            if (view.has_position) {
                ray.origin = view.position;
                ray.direction = (center + x * u + y * v - view.position).normalized();
            } else {
                ray.origin = center - (radius + 2.0 * h) * dir + x * u + y * v;
                ray.direction = dir;
            }
            rays.push_back(ray);
        }
}

}  // namespace

double estimate_point_spacing(const std::vector<Vec3>& points) {
    if (points.size() < 2) throw Error("at least 2 points are needed to estimate their spacing");
    std::vector<K::Point_3> pts;  // distinct points only: a duplicate is no neighbour
    for (auto i : distinct_point_indices(points)) pts.push_back(to_point(points[i]));
    KdTree tree(pts.begin(), pts.end());
    tree.build();
    if (pts.size() < 2) throw Error("all points coincide: their spacing is zero");
    const std::size_t stride = std::max<std::size_t>(1, pts.size() / 20000);
    std::vector<double> d;
    for (std::size_t i = 0; i < pts.size(); i += stride) {
        NeighbourSearch search(tree, pts[i], 2);
        for (const auto& [q, d2] : search)
            if (d2 > 0) {
                d.push_back(std::sqrt(d2));
                break;
            }
    }
    if (d.empty()) throw Error("all points coincide: their spacing is zero");
    std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
    return d[d.size() / 2];
}

std::size_t verify_by_sight_lines(const std::vector<DelaunaySphere>& spheres, std::vector<std::uint8_t>& inside,
                                  const RangeScan& scan, double tolerance, double spacing,
                                  const Progress& progress) {
    if (!(tolerance > 0) || !(spacing > 0)) throw Error("sight lines need a positive tolerance and spacing");
    progress.report("sight lines", 0.0);  // each setup step of a big set takes seconds: a report between
    const KeptSpheres kept = kept_spheres(spheres, inside);
    if (kept.centers.empty()) return 0;
    const SphereRayTree tree(kept.centers, kept.radii);
    progress.report("sight lines", 0.0);
    Vec3 center;
    double radius;
    bounds(kept, scan.points, center, radius);
    const double reach = 2.0 * radius + spacing;

    // Points that only have a direction (normals): their sight lines end at the first other
    // point they pass within half a spacing of, beyond two spacings from where they start.
    bool any_unviewed = false;
    for (auto v : scan.view) any_unviewed = any_unviewed || v < 0;
    std::unique_ptr<SphereRayTree> splats;
    if (any_unviewed) splats = std::make_unique<SphereRayTree>(scan.points, std::vector<double>(scan.points.size(), 0.5 * spacing));
    progress.report("sight lines", 0.0);

    tbb::enumerable_thread_specific<std::vector<std::uint32_t>> found;
    parallel_batches(scan.points.size(), "sight lines", progress, [&](std::size_t i) {
        RaySegment ray;
        ray.origin = scan.points[i];
        const Vec3 end = sight_line_end(scan, i, reach);
        ray.t_max = (end - ray.origin).norm();
        if (!(ray.t_max > 0)) return;
        ray.direction = (end - ray.origin) / ray.t_max;
        if (scan.view[i] < 0) {
            const Vec3 p = scan.points[i];
            const double near2 = 4.0 * spacing * spacing;
            const auto hit = splats->first_hit(ray, [&](std::uint32_t j) {
                return j == i || (scan.points[j] - p).squaredNorm() < near2;
            });
            if (hit.first >= 0) ray.t_max = std::min(ray.t_max, hit.second);
        }
        auto& local = found.local();
        tree.crossed(ray, tolerance, [&](std::uint32_t id) { local.push_back(id); });
    });
    progress.report("sight lines", 1.0);
    std::size_t removed = 0;
    for (const auto& local : found)
        for (auto id : local) {
            auto& flag = inside[kept.index[id]];
            removed += flag;
            flag = 0;
        }
    return removed;
}

std::size_t verify_by_view_rays(const std::vector<DelaunaySphere>& spheres, std::vector<std::uint8_t>& inside,
                                const RangeScan& scan, const std::vector<ScanView>& views, double delta,
                                double ray_spacing, VerificationReport* report, const Progress& progress) {
    if (!(delta > 0) || !(ray_spacing > 0)) throw Error("view rays need a positive delta and ray spacing");
    if (views.empty()) throw Error("view rays need at least one view");
    progress.report("view rays", 0.0);  // reports between the setup steps, as for sight lines
    const KeptSpheres kept = kept_spheres(spheres, inside);
    if (kept.centers.empty()) return 0;
    const SphereRayTree tree(kept.centers, kept.radii);
    progress.report("view rays", 0.0);
    Vec3 center;
    double radius;
    bounds(kept, scan.points, center, radius);
    check_view_ray_count(views.size(), radius, ray_spacing);

    std::vector<K::Point_3> pts;
    pts.reserve(scan.points.size());
    for (const auto& p : scan.points) pts.push_back(to_point(p));
    KdTree points(pts.begin(), pts.end());
    points.build();
    progress.report("view rays", 0.0);

    std::vector<RaySegment> rays;
    for (std::size_t k = 0; k < views.size(); ++k) {
        view_rays(views[k], k, center, radius, ray_spacing, rays);
        progress.report("view rays", 0.0);
    }

    std::vector<std::uint8_t> removed(kept.centers.size(), 0);
    std::vector<std::uint32_t> active(rays.size());
    for (std::size_t i = 0; i < rays.size(); ++i) active[i] = static_cast<std::uint32_t>(i);
    std::size_t rounds = 0, total = 0;
    const auto skip = [&](std::uint32_t id) { return removed[id] != 0; };
    while (!active.empty() && rounds < kMaxRounds) {
        ++rounds;
        // Each ray in this round sees the removals of the rounds before only.
        std::vector<std::int64_t> rejected(active.size(), -1);
        // The first round is most of the work (0 to 0.9); later rounds report 0.9 (and can be
        // cancelled all the same).
        parallel_batches(
            active.size(), "view rays", progress,
            [&](std::size_t a) {
                const RaySegment& ray = rays[active[a]];
                const auto hit = tree.first_hit(ray, skip);
                if (hit.first < 0) return;
                const Vec3 q = ray.origin + hit.second * ray.direction;
                if (points.search_any_point(FuzzySphere(to_point(q), delta, 0.0))) return;
                rejected[a] = hit.first;
            },
            rounds == 1 ? 0.0 : 0.9, 0.9);
        std::vector<std::uint32_t> next;
        for (std::size_t a = 0; a < active.size(); ++a)
            if (rejected[a] >= 0) {
                next.push_back(active[a]);
                if (!removed[std::size_t(rejected[a])]) {
                    removed[std::size_t(rejected[a])] = 1;
                    ++total;
                }
            }
        active.swap(next);
    }
    progress.report("view rays", 1.0);
    for (std::size_t id = 0; id < removed.size(); ++id)
        if (removed[id]) inside[kept.index[id]] = 0;
    if (report) {
        report->rays += rays.size();
        report->rounds += rounds;
    }
    return total;
}

void check_verification_options(const VerificationOptions& options) {
    const std::pair<const char*, double> automatic[] = {
        {"delta", options.delta}, {"ray spacing", options.ray_spacing}, {"tolerance", options.tolerance}};
    for (const auto& [name, x] : automatic)
        if (!(x >= 0) || !std::isfinite(x))
            throw Error(std::string("verification: the ") + name + " must be a finite number >= 0 (0 = automatic), got " +
                        fmt(x));
    if (!std::isfinite(options.skin_radius))
        throw Error("verification: the skin radius must be a finite number (0 = the spacing, negative = no skin), got " +
                    fmt(options.skin_radius));
    if (options.views < 2 || options.views > 1000)
        throw Error("verification: views must be between 2 and 1000, got " + std::to_string(options.views));
}

VerificationReport verify_scan_spheres(const std::vector<DelaunaySphere>& spheres, std::vector<std::uint8_t>& inside,
                                       const RangeScan& scan, const VerificationOptions& options,
                                       const Progress& progress) {
    check_verification_options(options);
    const VerificationPlan plan = plan_verification(scan, options);
    VerificationReport report;
    report.method = plan.method;
    if (plan.method == Verification::None) return report;
    report.spacing = plan.spacing;
    const double split = plan.lines && plan.rays ? 0.5 : plan.lines ? 1.0 : 0.0;  // of the whole, both taking about as long
    if (plan.lines)
        report.removed_by_sight_lines = verify_by_sight_lines(spheres, inside, scan, plan.tolerance, plan.spacing,
                                                             progress.slice(0.0, split));
    if (plan.rays) {
        report.delta = plan.delta;
        report.removed_by_view_rays = verify_by_view_rays(spheres, inside, scan, plan.views, plan.delta,
                                                          plan.ray_spacing, &report, progress.slice(split, 1.0));
    }
    return report;
}

namespace detail {

void check_view_ray_budget(const RangeScan& scan, const VerificationOptions& options) {
    check_verification_options(options);
    const VerificationPlan plan = plan_verification(scan, options);
    if (!plan.rays || scan.points.empty()) return;
    // The rays cover the bounds of the points and the kept spheres: the points' alone give
    // a lower bound on their number.
    Vec3 lo = scan.points[0], hi = scan.points[0];
    for (const auto& p : scan.points) {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
    }
    check_view_ray_count(plan.views.size(), 0.5 * (hi - lo).norm(), plan.ray_spacing);
}

}  // namespace detail

}  // namespace uos
