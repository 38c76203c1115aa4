// Range scans (uos/core/range_scan.h): validate_scan refuses mismatched lengths, non-finite
// values, zero directions, bad view indices and views, and points at or not facing their
// scanner, each message naming the scan and the offending point, view or field; it normalises
// directions in place. sight_line_end and append_scan against hand-known answers.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "uos/core/error.h"
#include "uos/core/range_scan.h"

namespace uos {
namespace {

const double NaN = std::numeric_limits<double>::quiet_NaN();
const double INF = std::numeric_limits<double>::infinity();

/// Three points: 0 seen by an orthographic view along +z, 1 by a scanner at (0, 0, 10),
/// 2 with only a direction (a normal).
RangeScan three_points() {
    RangeScan s;
    s.points = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
    s.directions = {Vec3(0, 0, 2), Vec3(-1, 0, 10), Vec3(0, 3, 4)};
    s.view = {0, 1, -1};
    ScanView ortho;
    ortho.direction = Vec3(0, 0, 5);
    ScanView scanner;
    scanner.position = Vec3(0, 0, 10);
    scanner.has_position = true;
    s.views = {ortho, scanner};
    s.spacing = 0.01;
    return s;
}

/// The message of the Error validate_scan throws on @p s ("" when it throws none).
std::string refusal(RangeScan s, const std::string& what = "scan.ply") {
    try {
        validate_scan(s, what);
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

TEST(RangeScan, AValidScanIsNormalisedInPlace) {
    RangeScan s = three_points();
    validate_scan(s, "scan.ply");
    ASSERT_EQ(s.size(), 3u);
    EXPECT_NEAR((s.directions[0] - Vec3(0, 0, 1)).norm(), 0.0, 1e-15);
    EXPECT_NEAR((s.directions[1] - Vec3(-1, 0, 10) / std::sqrt(101.0)).norm(), 0.0, 1e-15);
    EXPECT_NEAR((s.directions[2] - Vec3(0, 0.6, 0.8)).norm(), 0.0, 1e-15);
    EXPECT_NEAR((s.views[0].direction - Vec3(0, 0, 1)).norm(), 0.0, 1e-15);
    EXPECT_EQ(s.views[1].position, Vec3(0, 0, 10));  // a scanner's position is kept
    EXPECT_EQ(s.points, three_points().points);      // points untouched
    EXPECT_EQ(s.view, three_points().view);
    EXPECT_EQ(s.spacing, 0.01);
    // Directions of 1e200 are normalised without squaring to infinity (a stable norm).
    RangeScan big = three_points();
    big.directions[2] = Vec3(0, 3e200, 4e200);
    validate_scan(big, "scan.ply");
    EXPECT_NEAR((big.directions[2] - Vec3(0, 0.6, 0.8)).norm(), 0.0, 1e-15);
    // Empty: valid; no view indices: all filled in as -1 (direction only).
    RangeScan empty;
    EXPECT_NO_THROW(validate_scan(empty, "scan.ply"));
    RangeScan normals;
    normals.points = {Vec3(0, 0, 0), Vec3(1, 1, 1)};
    normals.directions = {Vec3(1, 0, 0), Vec3(0, -2, 0)};
    validate_scan(normals, "normals");
    EXPECT_EQ(normals.view, (std::vector<std::int32_t>{-1, -1}));
    EXPECT_EQ(normals.directions[1], Vec3(0, -1, 0));
}

TEST(RangeScan, LengthsThatDifferNameBothCounts) {
    RangeScan s = three_points();
    s.directions.pop_back();
    EXPECT_EQ(refusal(s), "scan.ply: 3 points but 2 directions");
    s = three_points();
    s.view.push_back(0);
    EXPECT_EQ(refusal(s, "lidar"), "lidar: 3 points but 4 view indices");
}

TEST(RangeScan, SpacingMustBeFiniteAndNotNegative) {
    for (const double bad : {-0.1, NaN, INF}) {
        RangeScan s = three_points();
        s.spacing = bad;
        EXPECT_EQ(refusal(s), "scan.ply: the scan spacing must be a finite number >= 0") << bad;
    }
    RangeScan unknown = three_points();
    unknown.spacing = 0.0;  // unknown
    EXPECT_EQ(refusal(unknown), "");
}

TEST(RangeScan, BadViewsNameTheView) {
    RangeScan s = three_points();
    s.views[0].direction = Vec3::Zero();
    EXPECT_EQ(refusal(s), "scan.ply: view 0 has a zero or non-finite direction");
    s = three_points();
    s.views.push_back(s.views[0]);
    s.views[2].direction = Vec3(0, NaN, 1);
    EXPECT_EQ(refusal(s), "scan.ply: view 2 has a zero or non-finite direction");
    s.views[2].direction = Vec3(INF, 0, 1);
    EXPECT_EQ(refusal(s), "scan.ply: view 2 has a zero or non-finite direction");
    s = three_points();
    s.views[1].position = Vec3(0, INF, 0);
    EXPECT_EQ(refusal(s), "scan.ply: scanner 1 is not finite");
    // A scanner's direction is not used: zero is fine there.
    s = three_points();
    s.views[1].direction = Vec3::Zero();
    EXPECT_EQ(refusal(s), "");
}

TEST(RangeScan, BadPointsNameThePoint) {
    RangeScan s = three_points();
    s.points[2] = Vec3(0, NaN, 0);
    EXPECT_EQ(refusal(s), "scan.ply: point 2 has a NaN or infinite coordinate");
    s = three_points();
    s.points[0] = Vec3(-INF, 0, 0);
    EXPECT_EQ(refusal(s), "scan.ply: point 0 has a NaN or infinite coordinate");
    s = three_points();
    s.directions[2] = Vec3(0, 0, NaN);
    EXPECT_EQ(refusal(s), "scan.ply: point 2 has a NaN or infinite direction");
    s = three_points();
    s.directions[0] = Vec3::Zero();  // orthographic: nothing to fill it in from
    EXPECT_EQ(refusal(s), "scan.ply: point 0 has a zero direction");
    s = three_points();
    s.directions[2] = Vec3::Zero();
    EXPECT_EQ(refusal(s), "scan.ply: point 2 has a zero direction");
    // The first bad point is named.
    s = three_points();
    s.directions[0] = Vec3::Zero();
    s.points[2] = Vec3(NaN, 0, 0);
    EXPECT_EQ(refusal(s), "scan.ply: point 0 has a zero direction");
}

TEST(RangeScan, ViewIndicesOutOfRangeNameThePointAndTheViews) {
    RangeScan s = three_points();
    s.view[1] = 2;  // == views.size()
    EXPECT_EQ(refusal(s), "scan.ply: point 1 has view 2 but there are 2 views");
    s.view[1] = -2;
    EXPECT_EQ(refusal(s), "scan.ply: point 1 has view -2 but there are 2 views");
    s = three_points();
    s.views.clear();
    EXPECT_EQ(refusal(s), "scan.ply: point 0 has view 0 but there are 0 views");
}

TEST(RangeScan, PointsSeenFromAScannerFaceIt) {
    // A zero direction is filled in towards the scanner.
    RangeScan s = three_points();
    s.directions[1] = Vec3::Zero();
    validate_scan(s, "scan.ply");
    EXPECT_NEAR((s.directions[1] - Vec3(-1, 0, 10) / std::sqrt(101.0)).norm(), 0.0, 1e-15);
    // A direction away from the scanner, or off it by more than 1e-6, is refused.
    s = three_points();
    s.directions[1] = Vec3(1, 0, -10);
    EXPECT_EQ(refusal(s), "scan.ply: point 1's direction does not point at its scanner");
    s.directions[1] = Vec3(-1, 0, 10) / std::sqrt(101.0) + Vec3(0, 2e-6, 0);
    EXPECT_EQ(refusal(s), "scan.ply: point 1's direction does not point at its scanner");
    s.directions[1] = Vec3(-1, 0, 10) / std::sqrt(101.0) + Vec3(0, 1e-7, 0);
    EXPECT_EQ(refusal(s), "");
    // A point at its scanner has no direction to it.
    s = three_points();
    s.points[1] = Vec3(0, 0, 10);
    EXPECT_EQ(refusal(s), "scan.ply: point 1 lies at its scanner position");
    // So far away that the distance overflows.
    s = three_points();
    s.views[1].position = Vec3(1e308, 0, 0);
    s.points[1] = Vec3(-1e308, 0, 0);
    s.directions[1] = Vec3(1, 0, 0);
    EXPECT_EQ(refusal(s), "scan.ply: point 1 is too far from its scanner position");
    // 1e200 away is fine (a stable norm): the direction is the unit one.
    s.views[1].position = Vec3(1e200, 0, 0);
    s.points[1] = Vec3(-1e200, 0, 0);
    s.directions[1] = Vec3::Zero();
    validate_scan(s, "scan.ply");
    EXPECT_EQ(s.directions[1], Vec3(1, 0, 0));
}

TEST(RangeScan, SightLinesEndAtTheScannerOrAReachAway) {
    RangeScan s = three_points();
    validate_scan(s, "scan.ply");
    EXPECT_EQ(sight_line_end(s, 1, 100.0), Vec3(0, 0, 10));  // the scanner, whatever the reach
    EXPECT_EQ(sight_line_end(s, 1, 0.0), Vec3(0, 0, 10));
    EXPECT_NEAR((sight_line_end(s, 0, 2.5) - Vec3(0, 0, 2.5)).norm(), 0.0, 1e-15);   // orthographic
    EXPECT_NEAR((sight_line_end(s, 2, 5.0) - Vec3(0, 4, 4)).norm(), 0.0, 1e-15);     // direction only
}

TEST(RangeScan, AppendRenumbersViewsAndCombinesTheSpacing) {
    RangeScan a = three_points();
    RangeScan b;
    b.points = {Vec3(5, 5, 5), Vec3(6, 6, 6)};
    b.directions = {Vec3(1, 0, 0), Vec3(0, 1, 0)};
    b.view = {0, -1};
    ScanView v;
    v.position = Vec3(9, 5, 5);
    v.has_position = true;
    b.views = {v};
    b.spacing = 0.03;
    append_scan(a, b);
    ASSERT_EQ(a.size(), 5u);
    EXPECT_EQ(a.points[3], Vec3(5, 5, 5));
    EXPECT_EQ(a.directions[4], Vec3(0, 1, 0));
    EXPECT_EQ(a.view, (std::vector<std::int32_t>{0, 1, -1, 2, -1}));
    ASSERT_EQ(a.views.size(), 3u);
    EXPECT_EQ(a.views[2].position, Vec3(9, 5, 5));
    EXPECT_TRUE(a.views[2].has_position);
    EXPECT_EQ(a.spacing, 0.03);  // the larger
    EXPECT_EQ(refusal(a), "");   // still a valid scan
    EXPECT_EQ(sight_line_end(a, 3, 1.0), Vec3(9, 5, 5));

    // Unknown spacing on either side: unknown.
    RangeScan c = three_points(), d = b;
    d.spacing = 0;
    append_scan(c, d);
    EXPECT_EQ(c.spacing, 0.0);
    RangeScan e = three_points();
    e.spacing = 0;
    append_scan(e, b);
    EXPECT_EQ(e.spacing, 0.0);
    // Into an empty scan: the other's spacing, whatever it is, and its views as they are.
    RangeScan f;
    append_scan(f, b);
    EXPECT_EQ(f.spacing, 0.03);
    EXPECT_EQ(f.view, b.view);
    RangeScan g;
    append_scan(g, d);
    EXPECT_EQ(g.spacing, 0.0);
    // Missing view indices (either side) become -1.
    RangeScan h = three_points();
    h.view.clear();
    RangeScan k = b;
    k.view.clear();
    append_scan(h, k);
    EXPECT_EQ(h.view, (std::vector<std::int32_t>{-1, -1, -1, -1, -1}));
    EXPECT_EQ(h.views.size(), 3u);
}

}  // namespace
}  // namespace uos
