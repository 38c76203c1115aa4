// Volume route (thesis 3.2) on analytic solids: properties (a)-(d) of METHOD.md section 1,
// Theorem 3 (Hausdorff <= sqrt(3) v) and determinism.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "test_support.h"
#include "uos/convert/internal/boundary_points.h"
#include "uos/convert/convert.h"
#include "uos/core/error.h"
#include "uos/surface/union_surface.h"

namespace uos {
namespace {

using test::analytic_solids;
using test::dense_solid;

class VolumeRoute : public ::testing::TestWithParam<test::AnalyticSolid> {};

TEST_P(VolumeRoute, GuaranteesOnVoxelsAndBoundaryPoints) {
    const auto& solid = GetParam();
    const double v = 0.08;
    const auto d = dense_solid(solid, v);
    VolumeGrid volume{d.grid, 0.0f, InsideRule::Below};
    ConvertOptions o;
    o.keep_boundary_points = true;
    const auto r = convert_volume(volume, o);
    ASSERT_GT(r.spheres.size(), 100u);
    EXPECT_EQ(r.boundary_points.size(), r.boundary_point_count);
    EXPECT_DOUBLE_EQ(r.voxel_size, v);
    // The thesis reports 2.5 to 3.5 spheres per boundary point.
    const double ratio = double(r.spheres.size()) / double(r.boundary_point_count);
    EXPECT_GT(ratio, 1.5);
    EXPECT_LT(ratio, 4.5);

    const UnionIndex index(r.spheres);
    const double tol = 1e-6 * v;
    std::size_t inside_voxels = 0, outside_voxels = 0;
    for (int i = 0; i < d.n; ++i)
        for (int j = 0; j < d.n; ++j)
            for (int k = 0; k < d.n; ++k) {
                const Vec3 p = d.position(i, j, k);
                const double depth = index.depth(p);
                if (d.value(i, j, k) < 0) {
                    ++inside_voxels;
                    ASSERT_GE(depth, -tol) << "(a) inside voxel " << i << "," << j << "," << k << " is in no sphere";
                } else {
                    ++outside_voxels;
                    ASSERT_LE(depth, tol) << "(b) outside voxel " << i << "," << j << "," << k << " is in a sphere";
                }
            }
    EXPECT_GT(inside_voxels, 100u);
    EXPECT_GT(outside_voxels, 100u);
    for (std::size_t b = 0; b < r.boundary_points.size(); ++b) {
        const double depth = index.depth(r.boundary_points[b]);
        ASSERT_GE(depth, -tol) << "(c) boundary point " << b << " is on no sphere";
        ASSERT_LE(depth, tol) << "(d) boundary point " << b << " is inside a sphere";
    }
}

// Theorem 3 holds for r-regular solids: every one but the sharp box.
class RegularSolid : public ::testing::TestWithParam<test::AnalyticSolid> {};

TEST_P(RegularSolid, Theorem3HausdorffWithinSqrt3Voxels) {
    const auto& solid = GetParam();
    const double v = 0.07;
    const auto d = dense_solid(solid, v);
    VolumeGrid volume{d.grid, 0.0f, InsideRule::Below};
    const auto r = convert_volume(volume, ConvertOptions{});
    const double bound = std::sqrt(3.0) * v;
    const Vec3 lo = Vec3::Constant(-solid.extent - 3 * v), hi = Vec3::Constant(solid.extent + 3 * v);
    auto sdf = [&](const Vec3& p) { return solid.sdf(p.x(), p.y(), p.z()); };
    EXPECT_EQ(test::hausdorff_violations(r.spheres, sdf, bound, v / 4, lo, hi), 0u) << solid.name;
    // The check can fail: at a twentieth of the bound it finds violations.
    EXPECT_GT(test::hausdorff_violations(r.spheres, sdf, bound / 20, v / 4, lo, hi, false), 0u) << solid.name;
}

INSTANTIATE_TEST_SUITE_P(AnalyticSolids, VolumeRoute, ::testing::ValuesIn(analytic_solids()),
                         [](const auto& info) { return info.param.name; });

std::vector<test::AnalyticSolid> regular_solids() {
    auto all = analytic_solids();
    all.erase(std::remove_if(all.begin(), all.end(), [](const auto& s) { return s.name == "box"; }), all.end());
    return all;
}
INSTANTIATE_TEST_SUITE_P(AnalyticSolids, RegularSolid, ::testing::ValuesIn(regular_solids()),
                         [](const auto& info) { return info.param.name; });

TEST(VolumeRouteDeterminism, SameInputSameSpheres) {
    const auto d = dense_solid(analytic_solids()[1], 0.06);
    VolumeGrid volume{d.grid, 0.0f, InsideRule::Below};
    const auto a = convert_volume(volume, ConvertOptions{});
    const auto b = convert_volume(volume, ConvertOptions{});
    ASSERT_EQ(a.spheres.size(), b.spheres.size());
    EXPECT_TRUE((a.spheres.centers.array() == b.spheres.centers.array()).all());
    EXPECT_TRUE((a.spheres.radii.array() == b.spheres.radii.array()).all());
}

TEST(VolumeRouteFog, InsideAboveThreshold) {
    // A density ball: 1 inside, 0 outside, smooth over a few voxels; inside where > 0.5.
    const auto d = dense_solid(analytic_solids()[0], 0.1);
    std::vector<float> fog(d.values.size());
    for (std::size_t i = 0; i < fog.size(); ++i) fog[i] = float(0.5 - 0.5 * std::tanh(d.values[i] / 0.1));
    auto grid = grid_from_dense(fog.data(), d.n, d.n, d.n, d.voxel, d.origin, 0.0f);
    const VolumeGrid volume = default_volume(grid);
    EXPECT_EQ(volume.rule, InsideRule::Above);
    EXPECT_FLOAT_EQ(volume.threshold, 0.5f);
    const auto r = convert_volume(volume, ConvertOptions{});
    ASSERT_GT(r.spheres.size(), 100u);
    for (Eigen::Index s = 0; s < r.spheres.centers.rows(); ++s)
        EXPECT_LE(r.spheres.centers.row(s).norm() + r.spheres.radii[s], 1.0 + 2 * d.voxel);
}

TEST(VolumeRouteErrors, NothingCrossesThreshold) {
    const auto d = dense_solid(analytic_solids()[0], 0.1);
    VolumeGrid volume{d.grid, -5.0f, InsideRule::Below};  // nothing is below -5
    try {
        convert_volume(volume, ConvertOptions{});
        FAIL() << "expected an error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("no voxels cross the threshold"), std::string::npos) << e.what();
    }
}

TEST(VolumeRouteOptions, MinRadiusAndHistogram) {
    const auto d = dense_solid(analytic_solids()[2], 0.08);
    VolumeGrid volume{d.grid, 0.0f, InsideRule::Below};
    const auto all = convert_volume(volume, ConvertOptions{});
    ConvertOptions o;
    o.min_radius = 0.1;
    const auto big = convert_volume(volume, o);
    EXPECT_EQ(all.spheres.size(), big.spheres.size() + big.removed_small);
    EXPECT_GT(big.removed_small, 0u);
    EXPECT_GE(big.spheres.radii.minCoeff(), 0.1);
    std::uint64_t total = 0;
    for (auto c : all.histogram.counts) total += c;
    EXPECT_EQ(total, all.spheres.size());
    EXPECT_DOUBLE_EQ(all.histogram.edges.front(), all.spheres.radii.minCoeff());
    EXPECT_DOUBLE_EQ(all.histogram.edges.back(), all.spheres.radii.maxCoeff());
}

}  // namespace
}  // namespace uos
