// boundary_points: one point per 6-connected inside/outside voxel pair, where the linear
// interpolation equals the threshold (checked against a brute-force scan of a dense grid).
#include <gtest/gtest.h>

#include <algorithm>

#include "test_support.h"
#include "uos/convert/internal/boundary_points.h"

namespace uos {
namespace {

TEST(BoundaryPoints, MatchBruteForceOverTheDenseGrid) {
    const auto d = test::dense_solid(test::analytic_solids()[1], 0.1);  // torus
    const VolumeGrid volume{d.grid, 0.0f, InsideRule::Below};
    auto points = boundary_points(volume);
    std::vector<Vec3> expected;
    for (int i = 0; i < d.n; ++i)
        for (int j = 0; j < d.n; ++j)
            for (int k = 0; k < d.n; ++k) {
                const int step[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
                for (const auto& s : step) {
                    const int a = i + s[0], b = j + s[1], c = k + s[2];
                    if (a >= d.n || b >= d.n || c >= d.n) continue;
                    const float va = d.value(i, j, k), vb = d.value(a, b, c);
                    if ((va < 0) == (vb < 0)) continue;
                    const double t = (0.0 - va) / double(vb - va);
                    expected.push_back(d.position(i, j, k) + t * (d.position(a, b, c) - d.position(i, j, k)));
                }
            }
    ASSERT_EQ(points.size(), expected.size());
    auto less = [](const Vec3& l, const Vec3& r) {
        return std::lexicographical_compare(l.data(), l.data() + 3, r.data(), r.data() + 3);
    };
    std::sort(points.begin(), points.end(), less);
    std::sort(expected.begin(), expected.end(), less);
    for (std::size_t p = 0; p < points.size(); ++p) ASSERT_LT((points[p] - expected[p]).norm(), 1e-9);
}

TEST(BoundaryPoints, SparseFogGridUsesTheBackgroundOutside) {
    // A 3x3x3 block of active voxels of value 1 in a grid with background 0: its 6 faces
    // each have 9 crossing pairs to inactive neighbours, interpolated to 0.5 voxel.
    init_openvdb();
    auto grid = openvdb::FloatGrid::create(0.0f);
    grid->fill(openvdb::CoordBBox(openvdb::Coord(0), openvdb::Coord(2)), 1.0f, true);
    const VolumeGrid volume{grid, 0.5f, InsideRule::Above};
    const auto points = boundary_points(volume);
    EXPECT_EQ(points.size(), 54u);
    for (const auto& p : points) {
        const double outside = std::max({-p.x(), p.x() - 2, -p.y(), p.y() - 2, -p.z(), p.z() - 2});
        EXPECT_NEAR(outside, 0.5, 1e-9);
    }
}

}  // namespace
}  // namespace uos
