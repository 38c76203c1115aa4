// Shared by the scan and ray-cast tests and bench/bench_scan.cpp: test models (a UV sphere, a
// shuffled and split soup), a simulated range scanner, and the quality figures they report.
#pragma once
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "uos/convert/convert.h"
#include "uos/convert/ray_cast_sampling.h"
#include "uos/core/range_scan.h"
#include "uos/core/triangle_mesh.h"
#include "uos/measure/surface_distance.h"

namespace uos::test {

using K = CGAL::Simple_cartesian<double>;

inline TriangleMesh uv_sphere(double radius, int rings, int segments) {
    TriangleMesh m;
    m.vertices.push_back(Vec3(0, 0, radius));
    for (int i = 1; i < rings; ++i) {
        const double t = M_PI * i / rings;
        for (int j = 0; j < segments; ++j) {
            const double p = 2 * M_PI * j / segments;
            m.vertices.push_back(radius * Vec3(std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), std::cos(t)));
        }
    }
    m.vertices.push_back(Vec3(0, 0, -radius));
    const auto ring = [&](int i, int j) { return std::uint32_t(1 + (i - 1) * segments + (j % segments)); };
    const std::uint32_t bottom = std::uint32_t(m.vertices.size() - 1);
    for (int j = 0; j < segments; ++j) {
        m.triangles.push_back({0, ring(1, j), ring(1, j + 1)});
        for (int i = 1; i + 1 < rings; ++i) {
            m.triangles.push_back({ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)});
            m.triangles.push_back({ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)});
        }
        m.triangles.push_back({ring(rings - 1, j), bottom, ring(rings - 1, j + 1)});
    }
    return m;
}

/// The triangles of @p mesh split (each into 1, 2 or 3 pieces, creating T-junctions),
/// every other one flipped at random, shuffled, and with no vertex shared: a soup.
inline TriangleMesh shuffled_split_soup(const TriangleMesh& mesh, unsigned seed) {
    std::mt19937 rng(seed);
    std::vector<std::array<Vec3, 3>> pieces;
    for (const auto& t : mesh.triangles) {
        const Vec3 a = mesh.vertices[t[0]], b = mesh.vertices[t[1]], c = mesh.vertices[t[2]];
        switch (rng() % 3) {
            case 0: pieces.push_back({a, b, c}); break;
            case 1: {
                const Vec3 m = 0.5 * (a + b);
                pieces.push_back({a, m, c});
                pieces.push_back({m, b, c});
                break;
            }
            default: {
                const Vec3 m = (a + b + c) / 3.0;
                pieces.push_back({a, b, m});
                pieces.push_back({b, c, m});
                pieces.push_back({c, a, m});
            }
        }
    }
    std::shuffle(pieces.begin(), pieces.end(), rng);
    TriangleMesh soup;
    for (auto& p : pieces) {
        if (rng() % 2) std::swap(p[1], p[2]);
        const auto base = std::uint32_t(soup.vertices.size());
        for (const auto& v : p) soup.vertices.push_back(v);
        soup.triangles.push_back({base, base + 1, base + 2});
    }
    return soup;
}

/// A simulated range scanner: @p scanners positions, each casting rays (first hits) through
/// a square grid of @p spacing on the plane through the model's centre facing it. @p rays,
/// when given, receives the number of rays cast.
inline RangeScan simulated_scan(const TriangleMesh& mesh, const std::vector<Vec3>& scanners, double spacing,
                                std::size_t* rays = nullptr) {
    using Tri = K::Triangle_3;
    using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, CGAL::AABB_triangle_primitive<K, std::vector<Tri>::const_iterator>>>;
    std::vector<Tri> tris;
    for (const auto& t : mesh.triangles) {
        const auto p = [&](int k) {
            const Vec3& v = mesh.vertices[t[std::size_t(k)]];
            return K::Point_3(v.x(), v.y(), v.z());
        };
        tris.emplace_back(p(0), p(1), p(2));
    }
    Tree tree(tris.begin(), tris.end());
    tree.build();
    Vec3 lo, hi;
    mesh_bounds(mesh, lo, hi);
    const Vec3 c = 0.5 * (lo + hi);
    const double R = 0.5 * (hi - lo).norm();
    RangeScan scan;
    if (rays) *rays = 0;
    for (std::size_t k = 0; k < scanners.size(); ++k) {
        ScanView view;
        view.has_position = true;
        view.position = scanners[k];
        scan.views.push_back(view);
        const Vec3 w = (c - scanners[k]).normalized();
        const Vec3 u = w.cross(std::abs(w.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY()).normalized();
        const Vec3 v = w.cross(u);
        const int n = int(std::ceil(R / spacing));
        for (int i = -n; i <= n; ++i)
            for (int j = -n; j <= n; ++j) {
                if (rays) ++*rays;
                const Vec3 target = c + (i + 0.37 * double(k % 3)) * spacing * u + (j + 0.61 * double(k % 5) / 5) * spacing * v;
                const Vec3 d = (target - scanners[k]).normalized();
                const K::Ray_3 ray(K::Point_3(scanners[k].x(), scanners[k].y(), scanners[k].z()),
                                   K::Vector_3(d.x(), d.y(), d.z()));
                const auto hit = tree.first_intersection(ray);
                if (!hit) continue;
                const auto* p = boost::get<K::Point_3>(&hit->first);
                if (!p) continue;
                scan.points.emplace_back(p->x(), p->y(), p->z());
                scan.directions.push_back((scanners[k] - scan.points.back()).normalized());
                scan.view.push_back(std::int32_t(k));
            }
    }
    return scan;
}

/// Scanners at 3 x the model's radius along view_directions(count).
inline std::vector<Vec3> scanner_ring(const TriangleMesh& mesh, int count) {
    Vec3 lo, hi;
    mesh_bounds(mesh, lo, hi);
    const Vec3 c = 0.5 * (lo + hi);
    const double R = 0.5 * (hi - lo).norm();
    std::vector<Vec3> out;
    for (const auto& d : view_directions(count)) out.push_back(c + 3.0 * R * d);
    return out;
}

struct Quality {
    SurfaceDistance distance;
    double h = 0;
    std::size_t spheres = 0, far = 0;
    double largest_far_radius = 0;
};

/// Two-sided Hausdorff to @p reference in units of @p h (the union sampled at h, the mesh at
/// h / 2: the values are within about h of the exact ones), with the spheres whose surface
/// reaches farther than 3 h from it (stray spheres).
inline Quality quality(const ConvertResult& r, const TriangleMesh& reference, double h) {
    Quality q;
    q.h = h;
    q.spheres = r.spheres.size();
    q.distance = union_mesh_distance(r.spheres, reference, h, 0.5 * h, 3.0 * h);
    q.far = q.distance.far_spheres.size();
    for (auto i : q.distance.far_spheres) q.largest_far_radius = std::max(q.largest_far_radius, r.spheres.radii[i]);
    return q;
}

inline void print(const std::string& name, const ConvertResult& r, const Quality& q) {
    std::printf("%-26s %6zu points %7zu spheres (four-dot %zu, -%zu sight lines, -%zu view rays, +%zu skin): "
                "Hausdorff %.2f h (union->mesh %.2f, mesh->union %.2f), %zu spheres beyond 3 h (largest r %.2f h)\n",
                name.c_str(), r.boundary_point_count, r.spheres.size(), r.four_dot_inside,
                r.verification.removed_by_sight_lines, r.verification.removed_by_view_rays, r.skin_spheres,
                q.distance.hausdorff / q.h, q.distance.union_to_mesh / q.h, q.distance.mesh_to_union / q.h, q.far,
                q.largest_far_radius / q.h);
}

inline ConvertResult raycast(const TriangleMesh& mesh, int resolution, int views = 14) {
    RayCastOptions rays;
    rays.resolution = resolution;
    rays.views = views;
    return convert_mesh_raycast(mesh, ConvertOptions{}, rays);
}

}  // namespace uos::test
