#include "convert/conservative_fit.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/indexed_regular_triangulation.h"
#include "uos/surface/union_surface.h"

namespace uos::detail {

std::vector<Vec3> covering_surface_samples(const TriangleMesh& mesh, double radius) {
    const double edge = 1.5 * radius;
    std::vector<int> steps(mesh.triangles.size());
    std::size_t total = mesh.vertices.size();
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
        const auto& f = mesh.triangles[t];
        const Vec3 &a = mesh.vertices[f[0]], &b = mesh.vertices[f[1]], &c = mesh.vertices[f[2]];
        const double longest = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
        steps[t] = std::max(1, int(std::ceil(longest / edge)));
        const auto k = std::size_t(steps[t]);
        total += (k + 1) * (k + 2) / 2 - 3;
    }
    std::vector<Vec3> out;
    out.reserve(total);
    std::vector<char> used(mesh.vertices.size(), 0);
    for (const auto& f : mesh.triangles) used[f[0]] = used[f[1]] = used[f[2]] = 1;
    for (std::size_t v = 0; v < mesh.vertices.size(); ++v)
        if (used[v]) out.push_back(mesh.vertices[v]);
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
        const auto& f = mesh.triangles[t];
        const Vec3 &a = mesh.vertices[f[0]], &b = mesh.vertices[f[1]], &c = mesh.vertices[f[2]];
        const int k = steps[t];
        for (int i = 0; i <= k; ++i)
            for (int j = 0; i + j <= k; ++j) {
                if ((i == 0 && j == 0) || i == k || j == k) continue;  // the corners are in already
                out.push_back(a + (double(i) / k) * (b - a) + (double(j) / k) * (c - a));
            }
    }
    return out;
}

void grow_to_cover(std::vector<Ball>& balls, const std::vector<Vec3>& samples, double slack) {
    const Nearest near = nearest_balls(samples, balls);
    std::vector<double> before(balls.size()), grow(balls.size(), 0.0);
    for (std::size_t i = 0; i < samples.size(); ++i)
        grow[near.owner[i]] = std::max(grow[near.owner[i]], near.d[i] + slack);
    for (std::size_t j = 0; j < balls.size(); ++j) {
        before[j] = balls[j].r;
        // A little over the need, so that rounding cannot leave a sample just outside.
        balls[j].r += grow[j] + 1e-12 * balls[j].r;
    }
    shrink_keeping_cover(balls, before, samples, slack);
}

std::vector<PowerHole> uncovered_power_vertices_inside(const std::vector<Ball>& balls, const MeshDistance& dist) {
    using power::Regular;
    using power::WPoint;
    std::vector<std::pair<WPoint, std::uint32_t>> points;
    points.reserve(balls.size());
    for (std::size_t j = 0; j < balls.size(); ++j)
        points.emplace_back(WPoint(power::Point(balls[j].c.x(), balls[j].c.y(), balls[j].c.z()), balls[j].r * balls[j].r),
                            std::uint32_t(j));
    Regular rt(points.begin(), points.end());
    std::vector<PowerHole> out;
    if (rt.dimension() < 3) return out;  // no vertex: the complement has no bounded part
    const auto centre_of = rt.geom_traits().construct_weighted_circumcenter_3_object();
    for (auto cell = rt.finite_cells_begin(); cell != rt.finite_cells_end(); ++cell) {
        const power::Point v = centre_of(cell->vertex(0)->point(), cell->vertex(1)->point(), cell->vertex(2)->point(),
                                  cell->vertex(3)->point());
        const Vec3 x(v.x(), v.y(), v.z());
        // The cell's four balls are the ones of least power distance at its vertex.
        const Ball& b = balls[cell->vertex(0)->info()];
        if ((x - b.c).squaredNorm() - b.r * b.r <= 0) continue;
        if (!std::isfinite(x.squaredNorm())) continue;
        if (dist.signed_distance(x) < 0)
            out.push_back({x, {cell->vertex(0)->info(), cell->vertex(1)->info(), cell->vertex(2)->info(),
                               cell->vertex(3)->info()}});
    }
    return out;
}

double protrusion(const std::vector<Ball>& balls, const MeshDistance& dist, double spacing, std::vector<Vec3>& us,
                  std::vector<std::uint32_t>& uo, std::vector<double>& ur, double* worst_out) {
    const SphereSet set = to_sphere_set(balls);
    us = sample_union_surface(set, spacing, &uo);
    // Each sample costs an exact distance query, far from the mesh the dearest: a union much
    // larger than the mesh (a few spheres round a whole link) is sampled coarser instead.
    if (us.size() > kMaxProtrusionSamples)
        us = sample_union_surface(set, spacing * std::sqrt(double(us.size()) / double(kMaxProtrusionSamples)), &uo);
    ur.assign(us.size(), 0.0);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, us.size(), 256), [&](const auto& range) {
        for (std::size_t q = range.begin(); q != range.end(); ++q) ur[q] = -dist.signed_distance(us[q]);
    });
    double worst = 0, sum = 0;
    for (double r : ur)
        if (r < 0) {
            worst = std::max(worst, -r);
            sum -= r;
        }
    if (worst_out) *worst_out = worst;
    return worst + 2.0 * sum / double(std::max<std::size_t>(1, ur.size()));
}

ConservativeFit conservative_fit(const TriangleMesh& mesh, const MeshDistance& dist, std::vector<Ball> balls,
                                 double sample_spacing, double diag, const Progress& progress) {
    ConservativeFit out;
    // The surface: the lattice samples, each held with their covering radius as the slack.
    // A local search over centres and radii with the cover step in the loop (least-squares
    // moves, per-ball pattern search) did not lower the protrusion of hand or bunny below
    // this one growth of the balanced fit, so there is none.
    const double radius = diag / 1000.0;
    const auto cover = covering_surface_samples(mesh, radius);
    progress.report("fit: conservative", 0.1);
    grow_to_cover(balls, cover, radius);
    progress.report("fit: conservative", 0.6);
    // The inside: no hole of the union in the solid.
    // Each of a hole's four balls grows to hold it: growing only the one that needs least
    // lets the cavity slide along (on a cube with its corners' balls, it moved half the
    // side in 8 rounds); the four close it from every side, and a round or two suffices.
    bool holes_left = true;
    for (int round = 0; round < 16 && holes_left; ++round) {
        const auto holes = uncovered_power_vertices_inside(balls, dist);
        holes_left = !holes.empty();
        for (const PowerHole& h : holes)
            for (std::uint32_t j : h.balls) balls[j].r = std::max(balls[j].r, (h.x - balls[j].c).norm() + radius);
    }
    out.certified = !holes_left;
    // The gap bound: a surface point within `radius` of sample i, which lies `depth` inside
    // some ball, is outside the union by at most radius - depth.
    double gap = 0;
    for (double d : nearest_balls(cover, balls).d) gap = std::max(gap, radius + d);
    out.worst_gap = std::max(0.0, gap);
    if (out.worst_gap > 1e-9 * diag) out.certified = false;
    progress.report("fit: conservative", 0.8);
    std::vector<Vec3> us;
    std::vector<std::uint32_t> uo;
    std::vector<double> ur;
    protrusion(balls, dist, std::min(1.5 * sample_spacing, 2.0 * radius), us, uo, ur, &out.worst_protrusion);
    out.covering_radius = radius;
    out.cover_samples = cover.size();
    out.balls = std::move(balls);
    progress.report("fit: conservative", 1.0);
    return out;
}

}  // namespace uos::detail
