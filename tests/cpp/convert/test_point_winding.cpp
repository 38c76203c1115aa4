// The winding-number route for oriented points: the solid of sampled real meshes (with
// holes, flipped as a whole, seen from views without normals), sheets of points made shells,
// and bad input.
#include <gtest/gtest.h>

#include <map>
#include <random>

#include "test_sampling.h"
#include "test_shapes.h"
#include "test_support.h"
#include "uos/convert/conversion_route.h"
#include "uos/convert/convert.h"
#include "uos/core/error.h"
#include "uos/convert/internal/fast_winding_number.h"
#include "uos/io/mesh_io.h"
#include "uos/convert/internal/point_splats.h"
#include "uos/convert/ray_cast_sampling.h"
#include "uos/surface/union_surface.h"

namespace uos {
namespace {

ConvertOptions at_voxel(double v) {
    ConvertOptions o;
    o.voxel_size = v;
    return o;
}

/// The closed mesh's union at @p resolution, its voxel size, and samples with normals.
struct Sampled {
    TriangleMesh mesh;
    ConvertResult closed;
    std::vector<Vec3> points, normals;
};

Sampled sampled(const std::string& name, int resolution, std::size_t count) {
    // The closed conversions are shared by the tests (each costs seconds).
    static std::map<std::pair<std::string, int>, std::pair<TriangleMesh, ConvertResult>> closed;
    auto it = closed.find({name, resolution});
    if (it == closed.end()) {
        TriangleMesh mesh = read_mesh(test::cgal_mesh(name));
        ConvertOptions o;
        o.resolution = resolution;
        ConvertResult r = convert_mesh(mesh, o);
        it = closed.emplace(std::make_pair(name, resolution), std::make_pair(std::move(mesh), std::move(r))).first;
    }
    Sampled s;
    s.mesh = it->second.first;
    s.closed = it->second.second;
    s.points = test::surface_samples(s.mesh, count, 17, &s.normals);
    return s;
}


TEST(PointWinding, SampledMeshesGiveTheClosedSolid) {
    // About 2 and about 0.5 points per voxel face of the surface (the bunny at 64 has
    // some 25,000 surface voxels).
    for (const auto& [name, count] : std::vector<std::pair<std::string, std::size_t>>{
             {"bunny00.off", 60000}, {"bunny00.off", 15000}, {"hand.off", 30000}}) {
        const auto s = sampled(name, 64, count);
        const double v = s.closed.voxel_size;
        const auto r = convert_points_winding(s.points, s.normals, at_voxel(v));
        const double iou = test::union_iou(s.closed.spheres, r.spheres, v);
        std::printf("%s, %zu points: IoU %.4f, %zu spheres (closed %zu), %zu shell voxels\n", name.c_str(), count,
                    iou, r.spheres.size(), s.closed.spheres.size(), r.shell_voxels);
        EXPECT_GE(iou, 0.97) << name << " " << count;
        EXPECT_EQ(r.shell_voxels, 0u) << name << ": a closed surface of points is no sheet";
        for (const auto& warning : r.warnings) ADD_FAILURE() << name << ": " << warning;
    }
}

TEST(PointWinding, HolesInTheSamplingAreSpanned) {
    // No points on 10% of the faces (patches of 0.25%): the w = 1/2 surface spans them.
    const auto s = sampled("bunny00.off", 64, 0);
    const auto holed = test::punch_holes(s.mesh, 0.10, 11, nullptr, 0.0025);
    std::vector<Vec3> n;
    const auto p = test::surface_samples(holed, 60000, 19, &n);
    const double v = s.closed.voxel_size;
    const auto r = convert_points_winding(p, n, at_voxel(v));
    const double iou = test::union_iou(s.closed.spheres, r.spheres, v);
    std::printf("bunny00, points on 90%% of the faces: IoU %.4f\n", iou);
    EXPECT_GE(iou, 0.97);
}

TEST(PointWinding, InwardNormalsAreFlippedWithAWarning) {
    auto s = sampled("hand.off", 48, 20000);
    const double v = s.closed.voxel_size;
    const auto a = convert_points_winding(s.points, s.normals, at_voxel(v));
    for (auto& n : s.normals) n = -n;
    const auto b = convert_points_winding(s.points, s.normals, at_voxel(v));
    ASSERT_EQ(a.spheres.size(), b.spheres.size());
    EXPECT_TRUE((a.spheres.radii.array() == b.spheres.radii.array()).all());
    ASSERT_FALSE(b.warnings.empty());
    EXPECT_NE(b.warnings.front().find("normals point inwards"), std::string::npos) << b.warnings.front();
}

TEST(PointWinding, ScansWithViewDirectionsGetFittedNormals) {
    // The ray-cast samples of the bunny carry the direction to their view, not a normal.
    const auto s = sampled("bunny00.off", 64, 0);
    RayCastOptions rays;
    rays.views = 14;
    rays.resolution = 128;
    rays.shell_thickness = -1;
    const RangeScan scan = ray_cast_mesh(s.mesh, rays);
    MeshConversionOptions o;
    o.route = Route::Winding;
    o.convert.voxel_size = s.closed.voxel_size;
    const auto r = convert_scan_route(scan, o);
    EXPECT_EQ(r.route, "winding");
    const double iou = test::union_iou(s.closed.spheres, r.spheres, s.closed.voxel_size);
    std::printf("bunny00 ray-cast scan (%zu points), fitted normals: IoU %.4f\n", scan.size(), iou);
    EXPECT_GE(iou, 0.97);
    ASSERT_FALSE(r.warnings.empty());
    EXPECT_NE(r.warnings.front().find("normals were fitted"), std::string::npos) << r.warnings.front();
    // Auto keeps the scan route (thesis 3.3) for point clouds.
    EXPECT_EQ(choose_scan_route(Route::Auto), Route::Scan);
    EXPECT_THROW(choose_scan_route(Route::Volume), Error);
}

TEST(PointWinding, ASheetOfPointsBecomesAShell) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-0.5, 0.5);
    std::vector<Vec3> p, n;
    for (int i = 0; i < 20000; ++i) {
        p.emplace_back(u(rng), u(rng), 0.0);
        n.emplace_back(0, 0, 1);
    }
    ConvertOptions o;
    o.resolution = 64;
    const auto r = convert_points_winding(p, n, o);
    ASSERT_GT(r.shell_voxels, 0u);
    EXPECT_NEAR(r.shell_thickness, 2 * r.voxel_size, 1e-12);
    // Nothing vanished: every point within the shell thickness of the union; a plate: no
    // sphere reaches beyond half the thickness and a voxel and a half from the plane.
    const UnionIndex index(r.spheres);
    double worst = 0;
    for (std::size_t i = 0; i < p.size(); i += 7) worst = std::max(worst, -index.depth(p[i]));
    EXPECT_LE(worst, r.shell_thickness);
    double reach = 0;
    for (Eigen::Index s = 0; s < r.spheres.centers.rows(); ++s)
        reach = std::max(reach, std::abs(r.spheres.centers(s, 2)) + r.spheres.radii[s]);
    EXPECT_LE(reach, 0.5 * r.shell_thickness + 1.5 * r.voxel_size);
}

TEST(PointWinding, BadPointsAreClearErrors) {
    const std::vector<Vec3> p = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
    const std::vector<Vec3> n(3, Vec3(0, 0, 1));
    const auto message = [](auto&& f) {
        try {
            f();
        } catch (const Error& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    EXPECT_NE(message([&] { convert_points_winding(p, {n[0]}, ConvertOptions{}); }).find("differ in length"),
              std::string::npos);
    EXPECT_NE(message([&] { convert_points_winding(p, {n[0], Vec3::Zero(), n[0]}, ConvertOptions{}); })
                  .find("point 1 has a zero normal"),
              std::string::npos);
    auto nan = p;
    nan[2].x() = std::nan("");
    EXPECT_NE(message([&] { convert_points_winding(nan, n, ConvertOptions{}); }).find("point 2"), std::string::npos);
    const std::vector<Vec3> same(5, Vec3(1, 2, 3));
    EXPECT_NE(message([&] { convert_points_winding(same, std::vector<Vec3>(5, Vec3(0, 0, 1)), ConvertOptions{}); })
                  .find("distinct points"),
              std::string::npos);
}

}  // namespace
}  // namespace uos
