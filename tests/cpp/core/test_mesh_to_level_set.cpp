// Mesh to level set (uos/core/mesh_to_level_set.h): a closed box's level set has the box's
// signed distance (negative inside) in its band and the band's background beyond it, in world
// space even far from the origin; flipped faces and several parts give the same solid; progress
// runs from 0 to 1 under one stage name and a callback returning false cancels.
#include <gtest/gtest.h>

#include <openvdb/openvdb.h>
#include <openvdb/tools/Interpolation.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "test_shapes.h"
#include "test_support.h"
#include "uos/core/error.h"
#include "uos/core/mesh_to_level_set.h"
#include "uos/core/progress.h"
#include "uos/io/mesh_io.h"

namespace uos {
namespace {

/// Signed distance to the box [lo, hi] (negative inside).
double box_sdf(const Vec3& p, const Vec3& lo, const Vec3& hi) {
    const Vec3 c = (lo + hi) / 2, h = (hi - lo) / 2;
    const Vec3 q = (p - c).cwiseAbs() - h;
    return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
}

/// The grid's value at world point @p p (trilinear).
double value_at(const openvdb::FloatGrid& grid, const Vec3& p) {
    const openvdb::tools::GridSampler<openvdb::FloatGrid, openvdb::tools::BoxSampler> s(grid);
    return s.wsSample(openvdb::Vec3d(p.x(), p.y(), p.z()));
}

/// Every active voxel holds the box's signed distance to float precision; every voxel within
/// 2 voxels of the surface is active; returns the active voxel count.
std::size_t expect_box_band(const openvdb::FloatGrid& grid, const Vec3& lo, const Vec3& hi, double voxel) {
    std::size_t n = 0, worse = 0;
    double worst = 0;
    for (auto it = grid.cbeginValueOn(); it; ++it, ++n) {
        const openvdb::Vec3d w = grid.indexToWorld(it.getCoord());
        const double err = std::abs(*it - box_sdf(Vec3(w.x(), w.y(), w.z()), lo, hi));
        worst = std::max(worst, err);
        worse += err > 1e-3 * voxel;
    }
    EXPECT_EQ(worse, 0u) << "worst error " << worst / voxel << " voxels";
    // The band: every lattice point within 2 voxels of the surface is active.
    const openvdb::Coord a = grid.transform().worldToIndexCellCentered(openvdb::Vec3d(lo.x(), lo.y(), lo.z()));
    const openvdb::Coord b = grid.transform().worldToIndexCellCentered(openvdb::Vec3d(hi.x(), hi.y(), hi.z()));
    const auto acc = grid.getConstAccessor();
    std::size_t missing = 0, near = 0;
    for (int i = a.x() - 4; i <= b.x() + 4; ++i)
        for (int j = a.y() - 4; j <= b.y() + 4; ++j)
            for (int k = a.z() - 4; k <= b.z() + 4; ++k) {
                const openvdb::Vec3d w = grid.indexToWorld(openvdb::Coord(i, j, k));
                if (std::abs(box_sdf(Vec3(w.x(), w.y(), w.z()), lo, hi)) > 2 * voxel) continue;
                ++near;
                missing += !acc.isValueOn(openvdb::Coord(i, j, k));
            }
    EXPECT_GT(near, 1000u);
    EXPECT_EQ(missing, 0u) << "of " << near << " lattice points within 2 voxels";
    return n;
}

// Faces off the voxel lattice (which starts at a multiple of the voxel size), so that no voxel
// lies exactly on the band's edge; the middle is over 3 voxels from every face.
const Vec3 LO(-1.02, -0.77, -0.58), HI(0.98, 0.83, 0.62);

TEST(MeshToLevelSet, ABoxHasItsSignedDistanceInTheBandAndTheBackgroundBeyond) {
    const double voxel = 0.1;
    const auto grid = mesh_to_level_set(test::box_mesh(LO, HI, 2), voxel);
    ASSERT_TRUE(grid);
    EXPECT_EQ(grid->getGridClass(), openvdb::GRID_LEVEL_SET);
    EXPECT_DOUBLE_EQ(grid->voxelSize()[0], voxel);
    EXPECT_DOUBLE_EQ(grid->voxelSize()[2], voxel);
    EXPECT_NEAR(grid->background(), 3 * voxel, 1e-6);  // the 3-voxel half band
    expect_box_band(*grid, LO, HI, voxel);
    // Sample points off the lattice, near a face (where trilinear interpolation of the
    // distance is exact): the distance itself, inside and outside.
    const Vec3 samples[] = {Vec3(0.0, 0.0, 0.59),  Vec3(0.0, 0.0, 0.65),   Vec3(0.93, 0.1, 0.0),
                            Vec3(-1.07, 0.0, 0.1), Vec3(0.3, -0.72, 0.0), Vec3(0.3, 0.86, 0.2)};
    for (const Vec3& p : samples) {
        const double d = box_sdf(p, LO, HI);
        EXPECT_GT(std::abs(d), 0.02) << p.transpose();
        EXPECT_LT(std::abs(d), 0.06) << p.transpose();
        EXPECT_NEAR(value_at(*grid, p), d, 0.01 * voxel) << p.transpose();
    }
    EXPECT_FLOAT_EQ(value_at(*grid, Vec3(0, 0, 0)), -grid->background());  // deep inside
    EXPECT_FLOAT_EQ(value_at(*grid, Vec3(0.2, -0.1, 0.05)), -grid->background());
    EXPECT_FLOAT_EQ(value_at(*grid, Vec3(3, 0, 0)), grid->background());   // far outside
    EXPECT_FLOAT_EQ(value_at(*grid, Vec3(0, 0, -2)), grid->background());
}

TEST(MeshToLevelSet, FlippedShuffledFacesAndSeveralPartsGiveTheSameSolid) {
    const double voxel = 0.1;
    const TriangleMesh box = test::box_mesh(LO, HI, 2);
    const auto a = mesh_to_level_set(box, voxel);
    const auto b = mesh_to_level_set(test::shuffled_flipped_soup(box, 7), voxel);
    EXPECT_EQ(a->activeVoxelCount(), b->activeVoxelCount());
    const auto acc = b->getConstAccessor();
    std::size_t differ = 0;
    for (auto it = a->cbeginValueOn(); it; ++it)
        differ += !acc.isValueOn(it.getCoord()) || std::abs(acc.getValue(it.getCoord()) - *it) > 1e-6;
    EXPECT_EQ(differ, 0u);
    // A second box 3 away: both parts are solid, with their own distances.
    const Vec3 shift(3, 0, 0);
    const auto two = mesh_to_level_set(test::combined(box, test::box_mesh(LO + shift, HI + shift, 2)), voxel);
    EXPECT_FLOAT_EQ(value_at(*two, Vec3(0, 0, 0)), -two->background());
    EXPECT_FLOAT_EQ(value_at(*two, shift), -two->background());
    EXPECT_FLOAT_EQ(value_at(*two, Vec3(1.5, 0, 0)), two->background());  // between them
    EXPECT_NEAR(value_at(*two, shift + Vec3(0.0, 0.0, 0.59)), -0.03, 0.01 * voxel);
    EXPECT_EQ(two->activeVoxelCount(), 2 * a->activeVoxelCount());
}

TEST(MeshToLevelSet, WorldSpaceFarFromTheOrigin) {
    // 1e7 away a float's spacing is 1: without working near the origin whole voxels would go.
    const double voxel = 0.1;
    const Vec3 far(1e7, -2e7, 3e7);
    const auto grid = mesh_to_level_set(test::box_mesh(LO + far, HI + far, 2), voxel);
    expect_box_band(*grid, LO + far, HI + far, voxel);
    EXPECT_NEAR(value_at(*grid, far + Vec3(0.0, 0.0, 0.59)), -0.03, 0.01 * voxel);
    EXPECT_NEAR(value_at(*grid, far + Vec3(-1.07, 0.0, 0.1)), 0.05, 0.01 * voxel);
    EXPECT_FLOAT_EQ(value_at(*grid, far), -grid->background());
}

/// Every report mesh_to_level_set makes of @p mesh at @p voxel.
std::vector<std::pair<std::string, double>> reports_of(const TriangleMesh& mesh, double voxel) {
    std::vector<std::pair<std::string, double>> reports;
    const auto grid = mesh_to_level_set(mesh, voxel, Progress([&](const std::string& stage, double f) {
                                            reports.emplace_back(stage, f);
                                            return true;
                                        }));
    EXPECT_GT(grid->activeVoxelCount(), 0);
    return reports;
}

TEST(MeshToLevelSet, ProgressRunsFromZeroToOneUnderOneStage) {
    const auto reports = reports_of(test::box_mesh(LO, HI, 2), 0.1);
    // 0 before OpenVDB starts, at least one report from inside it, 1 at the end.
    ASSERT_GE(reports.size(), 3u);
    EXPECT_EQ(reports.front().second, 0.0);
    EXPECT_EQ(reports.back().second, 1.0);
    for (std::size_t i = 0; i < reports.size(); ++i) {
        EXPECT_EQ(reports[i].first, "mesh to level set");
        EXPECT_GE(reports[i].second, 0.0);
        EXPECT_LE(reports[i].second, 1.0);
        if (i > 0) EXPECT_LE(reports[i - 1].second, reports[i].second) << "report " << i;
    }
}

TEST(MeshToLevelSet, ACallbackReturningFalseCancels) {
    const TriangleMesh box = test::box_mesh(LO, HI, 2);
    // At the first report (before OpenVDB starts).
    int calls = 0;
    EXPECT_THROW(mesh_to_level_set(box, 0.1, Progress([&](const std::string&, double) {
                                       ++calls;
                                       return false;
                                   })),
                 Cancelled);
    EXPECT_EQ(calls, 1);
    // At the second: inside OpenVDB, through its interrupter (asked at once, then every 0.1 s).
    std::vector<double> seen;
    EXPECT_THROW(mesh_to_level_set(box, 0.1, Progress([&](const std::string&, double f) {
                                       seen.push_back(f);
                                       return seen.size() < 2;
                                   })),
                 Cancelled);
    ASSERT_EQ(seen.size(), 2u);
    EXPECT_EQ(seen[0], 0.0);
    EXPECT_GE(seen[1], 0.0);
    EXPECT_LT(seen[1], 1.0);
}

/// The message of the Error mesh_to_level_set throws ("" when it throws none).
std::string refusal(const TriangleMesh& m, double voxel) {
    try {
        mesh_to_level_set(m, voxel);
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

TEST(MeshToLevelSet, BadVoxelSizesAreErrors) {
    const TriangleMesh box = test::box_mesh(LO, HI, 1);
    for (const double v : {0.0, -0.1, std::nan(""), HUGE_VAL, -HUGE_VAL}) {
        const std::string m = refusal(box, v);
        EXPECT_NE(m.find("mesh to level set: voxel size must be positive"), std::string::npos) << v << ": " << m;
    }
    // Over a million voxels along the box's longest side (2): refused before any work.
    const std::string m = refusal(box, 1.9e-6);
    EXPECT_NE(m.find("the mesh spans over a million voxels"), std::string::npos) << m;
    EXPECT_NE(m.find("use a larger voxel size"), std::string::npos) << m;
    // Under a million voxels along each side but over 5e7 voxel faces of surface (the box's
    // area is 15.04: 6.0e7 at 5e-4): refused before any work, with the voxel size that would do.
    const std::string faces = refusal(box, 5e-4);
    EXPECT_NE(faces.find("the surface covers about 60160000"), std::string::npos) << faces;
    EXPECT_NE(faces.find("use a voxel size of at least 0.000548"), std::string::npos) << faces;
    // A mesh with nothing in it, or a bad one, is refused (it gave a grid at infinity).
    EXPECT_NE(refusal(TriangleMesh{}, 0.1).find("mesh to level set: the mesh is empty"), std::string::npos);
    TriangleMesh nan_box = box;
    nan_box.vertices[3].x() = std::nan("");
    EXPECT_NE(refusal(nan_box, 0.1).find("vertex 3 has a NaN"), std::string::npos);
}

}  // namespace
}  // namespace uos
