// The scan and ray-cast routes (thesis 3.3, 3.4): view directions, ray casting, the
// four-dot-product test with its verification, and the models: meshes with holes,
// a shuffled and split triangle soup, and simulated range scans of the bunny.
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>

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

using K = CGAL::Simple_cartesian<double>;

TriangleMesh uv_sphere(double radius, int rings, int segments) {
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
TriangleMesh shuffled_split_soup(const TriangleMesh& mesh, unsigned seed) {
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
/// a square grid of @p spacing on the plane through the model's centre facing it.
RangeScan simulated_scan(const TriangleMesh& mesh, const std::vector<Vec3>& scanners, double spacing) {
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
std::vector<Vec3> scanner_ring(const TriangleMesh& mesh, int count) {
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
Quality quality(const ConvertResult& r, const TriangleMesh& reference, double h) {
    Quality q;
    q.h = h;
    q.spheres = r.spheres.size();
    q.distance = union_mesh_distance(r.spheres, reference, h, 0.5 * h, 3.0 * h);
    q.far = q.distance.far_spheres.size();
    for (auto i : q.distance.far_spheres) q.largest_far_radius = std::max(q.largest_far_radius, r.spheres.radii[i]);
    return q;
}

void print(const std::string& name, const ConvertResult& r, const Quality& q) {
    std::printf("%-26s %6zu points %7zu spheres (four-dot %zu, -%zu sight lines, -%zu view rays, +%zu skin): "
                "Hausdorff %.2f h (union->mesh %.2f, mesh->union %.2f), %zu spheres beyond 3 h (largest r %.2f h)\n",
                name.c_str(), r.boundary_point_count, r.spheres.size(), r.four_dot_inside,
                r.verification.removed_by_sight_lines, r.verification.removed_by_view_rays, r.skin_spheres,
                q.distance.hausdorff / q.h, q.distance.union_to_mesh / q.h, q.distance.mesh_to_union / q.h, q.far,
                q.largest_far_radius / q.h);
}

ConvertResult raycast(const TriangleMesh& mesh, int resolution, int views = 14) {
    RayCastOptions rays;
    rays.resolution = resolution;
    rays.views = views;
    return convert_mesh_raycast(mesh, ConvertOptions{}, rays);
}

TEST(ViewDirections, CubeSetsAndFibonacciLatticesAreUnitAndSpread) {
    for (int count : {6, 14, 26, 2, 10, 50, 200}) {
        const auto dirs = view_directions(count);
        ASSERT_EQ(dirs.size(), std::size_t(count));
        double closest = M_PI;
        for (std::size_t i = 0; i < dirs.size(); ++i) {
            EXPECT_NEAR(dirs[i].norm(), 1.0, 1e-12);
            for (std::size_t j = 0; j < i; ++j)
                closest = std::min(closest, std::acos(std::clamp(dirs[i].dot(dirs[j]), -1.0, 1.0)));
        }
        // Spread: no two directions closer than half the spacing of an even covering.
        EXPECT_GT(closest, 0.5 * std::sqrt(4 * M_PI / count)) << count;
    }
    const auto six = view_directions(6);
    for (int a = 0; a < 3; ++a)
        for (double s : {1.0, -1.0}) {
            Vec3 d = Vec3::Zero();
            d[a] = s;
            EXPECT_TRUE(std::any_of(six.begin(), six.end(), [&](const Vec3& x) { return (x - d).norm() < 1e-15; }));
        }
    EXPECT_THROW(view_directions(1), Error);
    EXPECT_THROW(view_directions(1001), Error);
}

TEST(RayCast, HitsLieOnTheModelAndFaceTheirViewer) {
    const TriangleMesh sphere = uv_sphere(1.0, 32, 64);
    RayCastOptions o;
    o.resolution = 40;
    const RangeScan scan = ray_cast_mesh(sphere, o);
    const double h = 2.0 / 40;
    EXPECT_DOUBLE_EQ(scan.spacing, h);
    ASSERT_EQ(scan.views.size(), 14u);
    std::vector<std::size_t> per_view(14, 0);
    const double inscribed = std::cos(M_PI / 32);  // the polygon lies between this and 1
    for (std::size_t i = 0; i < scan.size(); ++i) {
        const Vec3& p = scan.points[i];
        EXPECT_LE(p.norm(), 1.0 + 1e-9);
        EXPECT_GE(p.norm(), inscribed * inscribed);
        ASSERT_GE(scan.view[i], 0);
        EXPECT_EQ(scan.directions[i], scan.views[std::size_t(scan.view[i])].direction);
        // Seen from outside: the facet hit faces the viewer (its normal is within the facet's
        // angular size, about 0.1, of p).
        EXPECT_GT(p.dot(scan.directions[i]), -0.1) << "a first hit is seen from outside";
        ++per_view[std::size_t(scan.view[i])];
    }
    // Each view hits the sphere's disc: about pi r^2 / h^2 rays.
    for (auto n : per_view) EXPECT_NEAR(double(n), M_PI / (h * h), 0.03 * M_PI / (h * h));
}

TEST(RayCast, SheetsSeenFromBothSidesBecomeShells) {
    TriangleMesh sheet;
    sheet.vertices = {Vec3(-1, -1, 0), Vec3(1, -1, 0), Vec3(1, 1, 0), Vec3(-1, 1, 0)};
    sheet.triangles = {{0, 1, 2}, {0, 2, 3}};
    RayCastOptions o;
    o.views = 6;
    o.resolution = 20;
    o.shell_thickness = -1;  // as hit
    const RangeScan flat = ray_cast_mesh(sheet, o);
    std::set<std::array<double, 3>> distinct;
    for (const auto& p : flat.points) {
        EXPECT_NEAR(p.z(), 0.0, 1e-12);
        distinct.insert({p.x(), p.y(), p.z()});
    }
    EXPECT_EQ(distinct.size(), flat.size()) << "opposite views must not sample the same points";
    o.shell_thickness = 0.3;
    const RangeScan shell = ray_cast_mesh(sheet, o);
    ASSERT_EQ(shell.size(), flat.size());
    for (std::size_t i = 0; i < shell.size(); ++i)
        EXPECT_NEAR(shell.points[i].z(), 0.15 * shell.directions[i].z(), 1e-12);

    // As a solid: a shell 0.3 thick whose spheres stay within it and cover the sheet.
    const ConvertResult r = convert_scan(shell, ConvertOptions{});
    ASSERT_GT(r.spheres.size(), 0u);
    for (std::size_t i = 0; i < r.spheres.size(); ++i) {
        const double z = r.spheres.centers(Eigen::Index(i), 2), rad = r.spheres.radii[Eigen::Index(i)];
        EXPECT_LE(std::abs(z) + rad, 0.15 + 0.1 + 1e-9);  // within the shell, plus a ray spacing
    }
    const auto d = union_mesh_distance(r.spheres, sheet, 0.02);
    EXPECT_LT(d.hausdorff, 0.15 + 2 * 0.1);
}

TEST(RayCast, ClosedSolidsKeepTheirPoints) {
    const TriangleMesh bunny = read_mesh(test::cgal_mesh("bunny00.off"));
    RayCastOptions o;
    o.resolution = 48;
    o.shell_thickness = -1;
    const RangeScan as_hit = ray_cast_mesh(bunny, o);
    o.shell_thickness = 0;
    const RangeScan thickened = ray_cast_mesh(bunny, o);
    ASSERT_EQ(as_hit.size(), thickened.size());
    std::size_t moved = 0;
    for (std::size_t i = 0; i < as_hit.size(); ++i) moved += as_hit.points[i] != thickened.points[i];
    EXPECT_EQ(moved, 0u) << "the bunny has no part thinner than the ray spacing";
}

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

TEST(ScanRoute, MeshesWithHolesAreWithinAFewRaySpacings) {
    struct Case {
        const char* name;
        double hausdorff_h;  // bound on the two-sided Hausdorff, in ray spacings
        std::size_t far;     // bound on the spheres reaching beyond 3 h
    };
    // Measured at resolution 64 with 14 views, both surfaces sampled at h / 2 (README):
    // holes 1.5, cube-ouvert 2.0, elephant-with-holes 2.4, mech-holes-shark 5.1 h with 11
    // spheres beyond 3 h. Here the union is sampled at h, so the bound allows that accuracy.
    for (const Case& c : {Case{"holes.off", 2.5, 0}, Case{"cube-ouvert.off", 3.0, 0},
                          Case{"elephant-with-holes.off", 3.5, 0}, Case{"mech-holes-shark.off", 7.0, 40}}) {
        const TriangleMesh mesh = read_mesh(test::cgal_mesh(c.name));
        const ConvertResult r = raycast(mesh, 64);
        const Quality q = quality(r, mesh, r.voxel_size);
        print(c.name, r, q);
        EXPECT_LE(q.distance.hausdorff - q.distance.accuracy, c.hausdorff_h * q.h) << c.name;
        EXPECT_LE(q.far, c.far) << c.name;
        EXPECT_LE(q.largest_far_radius, 4.0 * q.h) << c.name << ": a large stray sphere";
    }
}

TEST(ScanRoute, ShuffledSplitSoupGivesTheClosedMeshesSolid) {
    const TriangleMesh bunny = read_mesh(test::cgal_mesh("bunny00.off"));
    const TriangleMesh soup = shuffled_split_soup(bunny, 11);
    ASSERT_GT(soup.triangles.size(), bunny.triangles.size());
    const ConvertResult from_soup = raycast(soup, 48);
    const Quality q = quality(from_soup, bunny, from_soup.voxel_size);
    print("bunny00 soup", from_soup, q);
    EXPECT_LE(q.distance.hausdorff - q.distance.accuracy, 1.5 * q.h);  // 1.67 h sampled at h / 2
    EXPECT_EQ(q.far, 0u);
    // The soup and the mesh are the same surface: the same number of hits, give or take
    // rays that graze an edge.
    const ConvertResult from_mesh = raycast(bunny, 48);
    EXPECT_NEAR(double(from_soup.boundary_point_count), double(from_mesh.boundary_point_count),
                0.001 * double(from_mesh.boundary_point_count));
}

TEST(ScanRoute, SimulatedScansOfTheBunnyFrom6To14Views) {
    const TriangleMesh bunny = read_mesh(test::cgal_mesh("bunny00.off"));
    Vec3 lo, hi;
    mesh_bounds(bunny, lo, hi);
    const double h = (hi - lo).maxCoeff() / 48;
    for (int views : {6, 10, 14}) {
        const RangeScan scan = simulated_scan(bunny, scanner_ring(bunny, views), h);
        const ConvertResult r = convert_scan(scan, ConvertOptions{});  // spacing unknown: sight lines
        EXPECT_EQ(r.verification.method, Verification::SightLines);
        const Quality q = quality(r, bunny, h);
        print("bunny00 scan, " + std::to_string(views) + " scanners", r, q);
        // 0.64-0.67 h sampled at h / 2; here within the sampling accuracy h of that.
        EXPECT_LE(q.distance.hausdorff - q.distance.accuracy, 1.0 * h) << views;
        EXPECT_EQ(q.far, 0u) << views;
    }
}

TEST(ScanRoute, BadScansAreClearErrors) {
    RangeScan few;
    few.points = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
    few.directions = {Vec3(0, 0, 1), Vec3(0, 0, 1), Vec3(0, 0, 1)};
    EXPECT_THROW(convert_scan(few, ConvertOptions{}), Error);
    RangeScan bad = few;
    bad.points.push_back(Vec3(0, 0, 1));
    bad.directions.push_back(Vec3::Zero());
    try {
        convert_scan(bad, ConvertOptions{});
        ADD_FAILURE() << "a zero direction was accepted";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("point 3"), std::string::npos) << e.what();
    }
    bad.directions.back() = Vec3(0, 0, std::nan(""));
    EXPECT_THROW(convert_scan(bad, ConvertOptions{}), Error);
    bad.directions.pop_back();
    EXPECT_THROW(convert_scan(bad, ConvertOptions{}), Error);  // lengths differ

    const TriangleMesh sphere = uv_sphere(1.0, 8, 16);
    RayCastOptions o;
    o.resolution = 1;
    EXPECT_THROW(ray_cast_mesh(sphere, o), Error);
    o.resolution = 100000;
    o.memory_limit_gb = 1;
    EXPECT_THROW(ray_cast_mesh(sphere, o), Error);
    o = RayCastOptions{};
    o.views = 1;
    EXPECT_THROW(ray_cast_mesh(sphere, o), Error);
    VerificationOptions v;
    v.delta = -1;
    const RangeScan scan = ray_cast_mesh(sphere, RayCastOptions{});
    EXPECT_THROW(convert_scan(scan, ConvertOptions{}, v), Error);
}

}  // namespace
}  // namespace uos
