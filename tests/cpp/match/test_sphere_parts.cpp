// segment_spheres (thesis 6.3.2): a tube is one part, the arms of a star get parts of their
// own (chains of single spheres through the thesis rule, thick arms through the normalized
// cuts), separate blobs never share a part, hidden and lone spheres are placed as stated,
// and on CGAL's hand (a closed fist) the thumb, the four fingers and the palm get parts of
// their own; bad input is an error.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <map>
#include <set>
#include <vector>

#include "test_support.h"
#include "uos/core/error.h"
#include "uos/convert/fit_spheres.h"
#include "uos/simplify/simplify.h"
#include "uos/match/sphere_parts.h"

namespace uos {
namespace {

using test::dense_hand;
using test::hand_mesh;

Vec3 center(const SphereSet& s, std::size_t i) { return s.centers.row(Eigen::Index(i)).transpose(); }

/// Labels lie in [0, count), every label is used, and parts are numbered in the order of
/// their lowest sphere; a second run gives the same labels.
void check_labels(const SphereSet& s, const SphereParts& p, const PartOptions& o = {}) {
    ASSERT_EQ(p.part.size(), s.size());
    std::uint32_t next = 0;
    for (std::uint32_t l : p.part) {
        ASSERT_LT(l, p.count);
        ASSERT_LE(l, next) << "parts are not numbered by their lowest sphere";
        if (l == next) ++next;
    }
    EXPECT_EQ(next, p.count);
    const SphereParts again = segment_spheres(s, o);
    EXPECT_EQ(again.part, p.part);
    EXPECT_EQ(again.count, p.count);
}

/// A small deterministic offset in [-a, a]^3 for sphere @p i.
Vec3 jitter(std::size_t i, double a) {
    auto h = [&](std::uint64_t k) { return double((i * 2654435761u + k * 40503u) % 1001u) / 500.0 - 1.0; };
    return a * Vec3(h(1), h(2), h(3));
}

/// @p count spheres along @p dir from @p start, radius @p r0 tapering linearly to @p r1,
/// each centre a third of the current radius beyond the previous one.
void add_tube(std::vector<Vec3>& c, std::vector<double>& r, const Vec3& start, const Vec3& dir, int count,
              double r0, double r1, double jitter_size = 0) {
    Vec3 p = start;
    for (int k = 0; k < count; ++k) {
        const double rk = r0 + (r1 - r0) * k / std::max(1, count - 1);
        c.push_back(p + jitter(c.size(), jitter_size));
        r.push_back(rk);
        p += dir.normalized() * rk / 3;
    }
}

/// @p n directions spread over the sphere (Fibonacci lattice).
std::vector<Vec3> spread_directions(int n) {
    std::vector<Vec3> out;
    for (int k = 0; k < n; ++k) {
        const double z = 1 - (2 * k + 1.0) / n, rho = std::sqrt(1 - z * z), phi = k * M_PI * (3 - std::sqrt(5.0));
        out.emplace_back(rho * std::cos(phi), rho * std::sin(phi), z);
    }
    return out;
}

/// The set of labels of spheres [first, last).
std::set<std::uint32_t> labels(const SphereParts& p, std::size_t first, std::size_t last) {
    return std::set<std::uint32_t>(p.part.begin() + std::ptrdiff_t(first), p.part.begin() + std::ptrdiff_t(last));
}

TEST(SphereParts, ATubeIsOnePart) {
    for (double jitter_size : {0.0, 0.02}) {
        SCOPED_TRACE("jitter " + std::to_string(jitter_size));
        std::vector<Vec3> c;
        std::vector<double> r;
        add_tube(c, r, Vec3::Zero(), Vec3(1, 0.2, 0), 20, 1.0, 0.5, jitter_size);
        const SphereSet s = make_sphere_set(c, r);
        const SphereParts p = segment_spheres(s);
        check_labels(s, p);
        EXPECT_EQ(p.count, 1u);
    }
}

TEST(SphereParts, EachArmOfAStarIsAPart) {
    for (int arms : {3, 4, 6}) {
        SCOPED_TRACE(std::to_string(arms) + " arms");
        std::vector<Vec3> c{Vec3::Zero()};
        std::vector<double> r{2.0};
        const auto dirs = spread_directions(arms);
        for (const Vec3& d : dirs) add_tube(c, r, 2.2 * d, d, 15, 0.5, 0.4);
        const SphereSet s = make_sphere_set(c, r);
        const SphereParts p = segment_spheres(s);
        check_labels(s, p);
        // Each arm is one part, and arms never share one; the hub (one sphere, a branching
        // part below min_part_size) joins an arm.
        std::set<std::uint32_t> seen;
        for (int a = 0; a < arms; ++a) {
            const auto arm = labels(p, 1 + 15 * a, 1 + 15 * (a + 1));
            ASSERT_EQ(arm.size(), 1u) << "arm " << a << " is split";
            EXPECT_TRUE(seen.insert(*arm.begin()).second) << "arm " << a << " shares a part";
        }
        EXPECT_EQ(p.count, std::uint32_t(arms));
        // Without merging, the hub is a part of its own.
        PartOptions keep;
        keep.min_part_size = 0;
        const SphereParts q = segment_spheres(s, keep);
        check_labels(s, q, keep);
        EXPECT_EQ(q.count, std::uint32_t(arms + 1));
        for (int a = 0; a < arms; ++a) EXPECT_NE(q.part[1 + 15 * a], q.part[0]);
    }
}

TEST(SphereParts, ThickArmsOfAStarAreSeparatedAndNotCutAcross) {
    // Arms of stations of a core sphere and four satellites: every sphere has three or more
    // skeleton neighbours, so the arms come apart through the normalized cuts.
    std::vector<Vec3> c{Vec3::Zero()};
    std::vector<double> r{2.0};
    const int arms = 4, stations = 14, per_arm = 5 * stations;
    for (const Vec3& d : spread_directions(arms)) {
        const Vec3 u = d.unitOrthogonal(), v = d.cross(u);
        for (int k = 0; k < stations; ++k) {
            const Vec3 p = d * (1.9 + 0.45 * k);
            c.push_back(p);
            r.push_back(0.6);
            for (int q = 0; q < 4; ++q) {
                const double a = q * M_PI / 2 + 0.3 * k;
                c.push_back(p + 0.3 * (std::cos(a) * u + std::sin(a) * v));
                r.push_back(0.35);
            }
        }
    }
    const SphereSet s = make_sphere_set(c, r);
    const SphereParts p = segment_spheres(s);
    check_labels(s, p);
    std::set<std::uint32_t> seen;
    for (int a = 0; a < arms; ++a) {
        const auto arm = labels(p, 1 + per_arm * a, 1 + per_arm * (a + 1));
        ASSERT_EQ(arm.size(), 1u) << "arm " << a << " is cut across";
        EXPECT_TRUE(seen.insert(*arm.begin()).second) << "arm " << a << " shares a part";
    }
    EXPECT_LE(p.count, std::uint32_t(arms + 1));
}

TEST(SphereParts, SeparateBlobsNeverShareAPart) {
    std::vector<Vec3> c;
    std::vector<double> r;
    // Two blobs 10 apart, each of 40 overlapping spheres (radii 0.6 to 1, centres in a cube
    // of side 1.7).
    for (int b = 0; b < 2; ++b)
        for (int k = 0; k < 40; ++k) {
            c.push_back(Vec3(10.0 * b, 0, 0) + 1.5 * jitter(std::size_t(k + 40 * b), 1.0) / std::sqrt(3.0));
            r.push_back(0.6 + 0.4 * std::abs(jitter(std::size_t(k), 1.0).x()));
        }
    const std::size_t lone = c.size();  // a sphere far from both
    c.push_back(Vec3(5, 8, 0));
    r.push_back(0.5);
    const std::size_t hidden = c.size();  // inside the union of blob 0: no power cell
    c.push_back(c[0]);
    r.push_back(0.5 * r[0]);
    const std::size_t twin = c.size();  // a duplicate of a sphere of blob 1
    c.push_back(c[45]);
    r.push_back(r[45]);
    const SphereSet s = make_sphere_set(c, r);
    for (std::uint32_t min_size : {0u, 3u, 1000u}) {
        SCOPED_TRACE("min part size " + std::to_string(min_size));
        PartOptions o;
        o.min_part_size = min_size;
        const SphereParts p = segment_spheres(s, o);
        check_labels(s, p, o);
        const auto blob0 = labels(p, 0, 40), blob1 = labels(p, 40, 80);
        for (std::uint32_t l : blob0) EXPECT_EQ(blob1.count(l), 0u) << "part " << l << " spans both blobs";
        EXPECT_EQ(blob0.count(p.part[lone]) + blob1.count(p.part[lone]), 0u) << "the lone sphere joined a blob";
        EXPECT_EQ(blob0.count(p.part[hidden]), 1u) << "the hidden sphere left its blob";
        EXPECT_EQ(blob1.count(p.part[twin]), 1u) << "the duplicate left its blob";
        if (min_size == 1000) {  // everything of a blob merges into one part
            EXPECT_EQ(blob0.size(), 1u);
            EXPECT_EQ(blob1.size(), 1u);
            EXPECT_EQ(p.count, 3u);
        }
    }
}

TEST(SphereParts, SmallSetsAndLoneSpheres) {
    EXPECT_EQ(segment_spheres(SphereSet{}).count, 0u);
    const SphereSet one = make_sphere_set({Vec3(1, 2, 3)}, {0.5});
    const SphereParts p1 = segment_spheres(one);
    EXPECT_EQ(p1.count, 1u);
    EXPECT_EQ(p1.part, std::vector<std::uint32_t>{0});
    // Two identical spheres (one vertex in the triangulation, no edge) are one part; two
    // disjoint ones two.
    const SphereSet twins = make_sphere_set({Vec3(0, 0, 0), Vec3(0, 0, 0)}, {1.0, 1.0});
    EXPECT_EQ(segment_spheres(twins).count, 1u);
    const SphereSet apart = make_sphere_set({Vec3(0, 0, 0), Vec3(3, 0, 0)}, {1.0, 1.0});
    const SphereParts pa = segment_spheres(apart);
    EXPECT_EQ(pa.count, 2u);
    EXPECT_NE(pa.part[0], pa.part[1]);
}

/// CGAL's hand.off is a closed fist: the wrist is cut flat at -z, the four fingers curl
/// side by side along x (little finger at -x, index at +x) with their middle phalanges
/// foremost (+z), the thumb lies across below them and its tip is the lowest point (-y).
/// The landmark of each finger is its foremost sphere: the sphere of largest z whose
/// centre lies within 0.04 of the finger's centre line in x (read off renders of the mesh).
struct HandLandmarks {
    std::size_t finger[4];  ///< little, ring, middle, index
    std::size_t thumb;
    std::size_t palm;       ///< the sphere nearest the volume-weighted centroid
};

HandLandmarks hand_landmarks(const SphereSet& s) {
    HandLandmarks m{};
    const double lines[4] = {-0.37, -0.23, -0.07, 0.15};
    for (int f = 0; f < 4; ++f) {
        double best = -std::numeric_limits<double>::infinity();
        for (std::size_t i = 0; i < s.size(); ++i)
            if (std::abs(center(s, i).x() - lines[f]) <= 0.04 && center(s, i).z() > best)
                best = center(s, i).z(), m.finger[f] = i;
        EXPECT_TRUE(std::isfinite(best)) << "no sphere on finger " << f;
    }
    Vec3 centroid = Vec3::Zero();
    double mass = 0;
    for (std::size_t i = 0; i < s.size(); ++i) {
        const double w = std::pow(s.radii[Eigen::Index(i)], 3);
        centroid += w * center(s, i);
        mass += w;
    }
    centroid /= mass;
    m.thumb = m.palm = 0;
    for (std::size_t i = 0; i < s.size(); ++i) {
        if (center(s, i).y() < center(s, m.thumb).y()) m.thumb = i;
        if ((center(s, i) - centroid).norm() < (center(s, m.palm) - centroid).norm()) m.palm = i;
    }
    return m;
}

std::string describe(const SphereParts& p) {
    std::map<std::uint32_t, int> size;
    for (std::uint32_t l : p.part) ++size[l];
    std::string out = std::to_string(p.count) + " parts of";
    for (const auto& [l, n] : size) out += " " + std::to_string(n);
    return out;
}

TEST(SphereParts, FistFingersThumbAndPalmGetPartsOfTheirOwn) {
    for (std::size_t count : {200, 300}) {
        SCOPED_TRACE(std::to_string(count) + " fitted spheres");
        FitOptions fo;
        fo.count = count;
        fo.measure = false;
        const SphereSet s = fit_spheres(hand_mesh(), dense_hand(), fo).spheres;
        const SphereParts p = segment_spheres(s);
        check_labels(s, p);
        std::cout << "hand, " << count << " fitted spheres: " << describe(p) << "\n";
        const HandLandmarks m = hand_landmarks(s);
        const std::uint32_t tips[5] = {p.part[m.finger[0]], p.part[m.finger[1]], p.part[m.finger[2]],
                                       p.part[m.finger[3]], p.part[m.thumb]};
        const char* names[5] = {"little", "ring", "middle", "index", "thumb"};
        for (int a = 0; a < 5; ++a) {
            EXPECT_NE(tips[a], p.part[m.palm]) << names[a] << " is in the palm's part";
            for (int b = a + 1; b < 5; ++b) EXPECT_NE(tips[a], tips[b]) << names[a] << " and " << names[b];
        }
        // Not by cutting the hand into crumbs: five fingers, the palm and a few more.
        EXPECT_LE(p.count, 12u);
    }
}

TEST(SphereParts, SimplifiedFistKeepsTheThumbApart) {
    // Simplification grows the spheres by up to its error bound (about a tenth of the hand
    // here), which fuses the curled fingers into one mass; the thumb still stands apart.
    for (double count : {200.0, 300.0}) {
        SCOPED_TRACE(std::to_string(int(count)) + " simplified spheres");
        SimplifyOptions so;
        so.mode = SimplifyMode::Count;
        so.value = count;
        const SphereSet s = simplify_spheres(dense_hand(), so).spheres;
        const SphereParts p = segment_spheres(s);
        check_labels(s, p);
        std::cout << "hand, " << int(count) << " simplified spheres: " << describe(p) << "\n";
        const HandLandmarks m = hand_landmarks(s);
        EXPECT_NE(p.part[m.thumb], p.part[m.palm]);
    }
}

TEST(SphereParts, BadInputIsAnError) {
    const SphereSet good = make_sphere_set({Vec3(0, 0, 0), Vec3(1, 0, 0)}, {1.0, 1.0});
    for (double angle : {90.0, 180.0, 45.0, 200.0, std::nan(""), std::numeric_limits<double>::infinity()}) {
        PartOptions o;
        o.skinny_angle_degrees = angle;
        EXPECT_THROW(segment_spheres(good, o), Error) << "angle " << angle;
    }
    PartOptions no_merge;
    no_merge.min_part_size = 0;
    EXPECT_NO_THROW(segment_spheres(good, no_merge));
    SphereSet nan_centre = good;
    nan_centre.centers(1, 2) = std::nan("");
    EXPECT_THROW(segment_spheres(nan_centre), Error);
    for (double radius : {0.0, -1.0, std::nan(""), std::numeric_limits<double>::infinity()}) {
        SphereSet bad = good;
        bad.radii[0] = radius;
        EXPECT_THROW(segment_spheres(bad), Error) << "radius " << radius;
    }
    SphereSet mismatched = good;
    mismatched.radii.resize(3);
    mismatched.radii << 1, 1, 1;
    EXPECT_THROW(segment_spheres(mismatched), Error);
}

}  // namespace
}  // namespace uos
