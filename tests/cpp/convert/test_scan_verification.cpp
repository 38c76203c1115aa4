// scan_verification (thesis 3.3): no kept sphere is crossed by a sight line or unconfirmed
// by view rays.
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>

#include "test_scans.h"
#include "test_support.h"
#include "uos/convert/internal/classify_by_normals.h"
#include "uos/convert/convert.h"
#include "uos/convert/internal/delaunay_spheres.h"
#include "uos/core/error.h"
#include "uos/io/mesh_io.h"
#include "uos/convert/ray_cast_sampling.h"
#include "uos/convert/internal/scan_verification.h"
#include "uos/measure/surface_distance.h"

namespace uos {
namespace {

using namespace test;

TEST(ScanVerification, NoKeptSphereIsCrossedBySightLinesOrUnconfirmedByViewRays) {
    const TriangleMesh knot = read_mesh(test::cgal_mesh("knot1.off"));
    RayCastOptions o;
    o.resolution = 24;
    const RangeScan scan = ray_cast_mesh(knot, o);
    const auto spheres = delaunay_spheres(scan.points);
    auto inside = classify_by_normals(spheres, scan.points, scan.directions);
    const double h = scan.spacing, tolerance = h / 20;
    const std::size_t four_dot = std::count(inside.begin(), inside.end(), 1);
    const std::size_t removed = verify_by_sight_lines(spheres, inside, scan, tolerance, h);
    EXPECT_GT(removed, 0u);
    EXPECT_EQ(std::size_t(std::count(inside.begin(), inside.end(), 1)), four_dot - removed);
    // Brute force: no sight line passes deeper than the tolerance into a kept sphere.
    for (std::size_t i = 0; i < scan.size(); i += 7) {
        const Vec3 a = scan.points[i], b = sight_line_end(scan, i, 10.0);
        for (std::size_t k = 0; k < spheres.size(); ++k) {
            if (!inside[k]) continue;
            const Vec3 ab = b - a;
            const double t = std::clamp((spheres[k].center - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
            const double dist = (a + t * ab - spheres[k].center).norm();
            ASSERT_GE(dist, spheres[k].radius - tolerance - 1e-12) << "point " << i << " sphere " << k;
        }
    }
    // View rays: afterwards the first kept sphere along each ray is confirmed by a point.
    const double delta = 1.0 * h;  // strict, so that some spheres go
    std::vector<ScanView> views = scan.views;
    const std::size_t by_rays = verify_by_view_rays(spheres, inside, scan, views, delta, h);
    std::printf("knot at 24: %zu four-dot, %zu removed by sight lines, %zu by view rays (delta = h)\n", four_dot,
                removed, by_rays);
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> uni(-0.6, 0.6);
    for (int trial = 0; trial < 300; ++trial) {
        const Vec3 d = views[std::size_t(trial) % views.size()].direction;
        const Vec3 origin = Vec3(uni(rng), uni(rng), uni(rng)) + 3.0 * d;
        double best = std::numeric_limits<double>::infinity();
        for (std::size_t k = 0; k < spheres.size(); ++k) {
            if (!inside[k]) continue;
            const Vec3 oc = spheres[k].center - origin;
            const double b = oc.dot(-d), disc = spheres[k].radius * spheres[k].radius - (oc.squaredNorm() - b * b);
            if (disc > 0 && b + std::sqrt(disc) > 0) best = std::min(best, std::max(0.0, b - std::sqrt(disc)));
        }
        if (!std::isfinite(best)) continue;
        const Vec3 q = origin - best * d;
        double nearest = std::numeric_limits<double>::infinity();
        for (const auto& p : scan.points) nearest = std::min(nearest, (p - q).norm());
        // The verifying rays are a lattice of spacing h: a ray between them may meet a sphere
        // that no verifying ray reached, within a spacing of a confirmed hit.
        EXPECT_LE(nearest, delta + 2.0 * h) << "trial " << trial;
    }
}

}  // namespace
}  // namespace uos
