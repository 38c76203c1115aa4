// ray_cast_sampling (thesis 3.4): view directions, and ray casting of meshes, sheets and
// closed solids.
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

}  // namespace
}  // namespace uos
