// The scan and ray-cast routes (thesis 3.3, 3.4) end to end, on the models: meshes
// with holes, a shuffled and split triangle soup, simulated range scans of the bunny, and bad
// scans.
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
    // Bad verification options are refused before any ray or Delaunay work: the progress
    // callback never hears of any.
    const RangeScan scan = ray_cast_mesh(sphere, RayCastOptions{});
    for (int field = 0; field < 5; ++field) {
        VerificationOptions v;
        const char* expected = "the delta must be";
        if (field == 0) v.delta = -1;
        if (field == 1) v.ray_spacing = std::nan(""), expected = "the ray spacing must be";
        if (field == 2) v.tolerance = std::numeric_limits<double>::infinity(), expected = "the tolerance must be";
        if (field == 3) v.skin_radius = std::nan(""), expected = "skin radius";
        if (field == 4) v.views = 1, expected = "views";
        int reports = 0;
        const Progress counted([&](const std::string&, double) { return ++reports, true; });
        for (int route = 0; route < 2; ++route) {
            try {
                if (route == 0) convert_scan(scan, ConvertOptions{}, v, counted);
                else convert_mesh_raycast(sphere, ConvertOptions{}, RayCastOptions{}, v, counted);
                ADD_FAILURE() << "field " << field << " route " << route << " was accepted";
            } catch (const Error& e) {
                EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
            }
        }
        EXPECT_EQ(reports, 0) << "field " << field;
    }
    // View rays over 50 million (the unit sphere's points, 1e-4 apart: about 1e9 per view)
    // are refused before the Delaunay step too, and by the verification itself.
    VerificationOptions fine;
    fine.method = Verification::ViewRays;
    fine.ray_spacing = 1e-4;
    int reports = 0;
    const Progress counted([&](const std::string&, double) { return ++reports, true; });
    try {
        convert_scan(scan, ConvertOptions{}, fine, counted);
        ADD_FAILURE() << "over 50 million view rays were accepted";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("over 50 million rays"), std::string::npos) << e.what();
    }
    EXPECT_EQ(reports, 0);
    std::vector<std::uint8_t> all(4, 1);
    std::vector<DelaunaySphere> one(4);
    for (auto& s : one) s = {Vec3::Zero(), 0.5, {0, 1, 2, 3}};
    try {
        verify_by_view_rays(one, all, scan, scan.views, 0.1, 1e-4);
        ADD_FAILURE() << "verify_by_view_rays accepted over 50 million rays";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("over 50 million rays"), std::string::npos) << e.what();
    }
    // A coarse spacing passes both checks.
    fine.ray_spacing = 0.5;
    EXPECT_NO_THROW(convert_scan(scan, ConvertOptions{}, fine));
}

}  // namespace
}  // namespace uos
