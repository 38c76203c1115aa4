// Matching the spheres of two models: exact optimality over all pairs, the left-over rule,
// alignment, symmetry.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <random>
#include <tuple>
#include <utility>

#include "test_support.h"
#include "uos/match/internal/assignment.h"
#include "uos/core/error.h"
#include "uos/match/sphere_matching.h"
#include "uos/match/sphere_parts.h"
#include "uos/match/internal/transform_fit.h"

using namespace uos;
using namespace uos::test;

namespace {

const SphereSet& hand_200() {
    static const SphereSet s = fitted_spheres(hand_mesh(), 48, 200);
    return s;
}
const SphereSet& knot_170() {
    static const SphereSet s = fitted_spheres(read_mesh(cgal_mesh("knot1.off")), 64, 170);
    return s;
}

/// The optimum over all n x k pairs, by a dense assignment, in B's normalised frame.
double dense_optimum(const MatchModel& a, const MatchModel& b, const MatchWeights& w) {
    Eigen::Matrix4d f = Eigen::Matrix4d::Identity();
    f.topLeftCorner<3, 3>() /= b.diameter;
    f.topRightCorner<3, 1>() = -b.centroid / b.diameter;
    const SphereSet an = transform_spheres(a.spheres, f), bn = transform_spheres(b.spheres, f);
    const bool swap = bn.size() < an.size();
    std::vector<AssignmentEdge> edges;
    for (std::uint32_t i = 0; i < an.size(); ++i)
        for (std::uint32_t j = 0; j < bn.size(); ++j) {
            const double dp = (an.centers.row(i) - bn.centers.row(j)).squaredNorm();
            const double dr = an.radii[i] - bn.radii[j];
            const double c = w.position * dp / 4 + w.size * dr * dr / 0.25 +
                             w.feature * feature_distance(a.features[i], b.features[j]) / 16;
            edges.push_back(swap ? AssignmentEdge{j, i, c} : AssignmentEdge{i, j, c});
        }
    const auto rows = std::uint32_t(std::min(an.size(), bn.size())), cols = std::uint32_t(std::max(an.size(), bn.size()));
    return solve_assignment(rows, cols, edges).cost;
}

}  // namespace

TEST(SphereMatching, OptimalOverAllPairsForEveryWeighting) {
    const MatchModel hand = prepare_match_model(hand_200());
    const MatchModel knot = prepare_match_model(knot_170());
    for (const MatchWeights w : {MatchWeights{1, 1, 1}, MatchWeights{1, 0, 0}, MatchWeights{0, 0, 1},
                                 MatchWeights{0.3, 1, 0.5}, MatchWeights{0, 1, 0}}) {
        MatchOptions o;
        o.weights = w;
        for (const bool hand_first : {true, false}) {
            const MatchModel& a = hand_first ? hand : knot;
            const MatchModel& b = hand_first ? knot : hand;
            const SphereMatch m = match_models_in_frame(a, b, Eigen::Matrix4d::Identity(), o);
            EXPECT_NEAR(m.optimal_cost, dense_optimum(a, b, w), 1e-9 * (1 + m.optimal_cost))
                << "weights " << w.position << " " << w.size << " " << w.feature << " hand first " << hand_first;
        }
    }
}

TEST(SphereMatching, LeftOversTakeThePartnerOfTheirNearestMatchedNeighbour) {
    const SphereMatch m = match_spheres(knot_170(), hand_200());  // A smaller
    const std::size_t n = knot_170().size(), k = hand_200().size();
    ASSERT_EQ(m.pairs.size(), k);
    ASSERT_EQ(m.optimal_pairs, n);
    std::vector<int> in_a(n, 0), in_b(k, 0);
    for (const auto& p : m.pairs) {
        ++in_a[p[0]];
        ++in_b[p[1]];
    }
    for (std::size_t i = 0; i < n; ++i) EXPECT_GE(in_a[i], 1) << "sphere " << i << " of A has no partner";
    for (std::size_t j = 0; j < k; ++j) EXPECT_EQ(in_b[j], 1) << "sphere " << j << " of B";
    // The rule: partner of the nearest matched sphere of B.
    std::vector<int> partner(k, -1);
    for (std::size_t q = 0; q < m.optimal_pairs; ++q) partner[m.pairs[q][1]] = int(m.pairs[q][0]);
    const SphereSet& b = hand_200();
    for (std::size_t q = m.optimal_pairs; q < m.pairs.size(); ++q) {
        const std::uint32_t j = m.pairs[q][1];
        double best = std::numeric_limits<double>::infinity();
        int expect = -1;
        for (std::size_t o = 0; o < k; ++o)
            if (partner[o] >= 0) {
                const double d = (b.centers.row(Eigen::Index(o)) - b.centers.row(j)).squaredNorm();
                if (d < best) best = d, expect = partner[o];
            }
        EXPECT_EQ(int(m.pairs[q][0]), expect);
    }
    EXPECT_NEAR(m.shape_distance, std::accumulate(m.cost.begin(), m.cost.end(), 0.0) / double(k), 1e-12);
    for (const double c : m.cost) {
        EXPECT_GE(c, 0.0);
        EXPECT_LE(c, 3.0);
    }
}

TEST(SphereMatching, SimilarCopyMatchesItselfAtDistanceZero) {
    std::mt19937 rng(12);
    std::normal_distribution<double> g;
    Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
    const Eigen::Matrix3d r = Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized().toRotationMatrix();
    t.topLeftCorner<3, 3>() = 1.7 * r;
    t.topRightCorner<3, 1>() = Vec3(3, -1, 2);
    const SphereSet& a = hand_200();
    const SphereSet b = transform_spheres(a, t);
    for (const Alignment al : {Alignment::Moments, Alignment::KeepTransforms}) {
        MatchOptions o;
        o.alignment = al;
        const SphereMatch m = match_spheres(a, b, o);
        if (al == Alignment::KeepTransforms) {
            // The rotation is kept, so position no longer matches; features and sizes still do.
            EXPECT_GT(m.shape_distance, 1e-4);
            continue;
        }
        EXPECT_LT(m.shape_distance, 1e-9);
        EXPECT_LT((m.alignment - t).norm(), 1e-6 * t.norm());
        std::size_t same = 0;
        for (const auto& p : m.pairs) same += p[0] == p[1];
        EXPECT_EQ(same, a.size());
        // Each pair's rotation is the applied one.
        double worst = 0;
        for (const auto& q : m.rotation) worst = std::max(worst, (q.toRotationMatrix() - r).norm());
        EXPECT_LT(worst, 1e-6);
    }
}

TEST(SphereMatching, DistanceIsSymmetric) {
    const double ab = match_spheres(hand_200(), knot_170()).shape_distance;
    const double ba = match_spheres(knot_170(), hand_200()).shape_distance;
    EXPECT_NEAR(ab, ba, 1e-9);
    EXPECT_GT(ab, 0.01);
}

TEST(SphereMatching, IterationsNeverIncreaseTheOptimalCost) {
    MatchOptions o;
    const SphereMatch m0 = match_spheres(hand_200(), knot_170(), o);
    o.iterations = 4;
    const SphereMatch m4 = match_spheres(hand_200(), knot_170(), o);
    EXPECT_LE(m4.optimal_cost, m0.optimal_cost + 1e-12);
    EXPECT_LE(m4.iterations, 4);
}

TEST(SphereMatching, RejectsBadInput) {
    const SphereSet one = make_sphere_set({Vec3(0, 0, 0)}, {1.0});
    EXPECT_THROW(match_spheres(SphereSet{}, one), Error);
    MatchOptions o;
    o.weights = {0, 0, 0};
    EXPECT_THROW(match_spheres(one, one, o), Error);
    o.weights = {1.5, 0, 0};
    EXPECT_THROW(match_spheres(one, one, o), Error);
    o.weights = {1, 1, 1};
    o.iterations = -1;
    EXPECT_THROW(match_spheres(one, one, o), Error);
    EXPECT_NEAR(match_spheres(one, one).shape_distance, 0.0, 1e-12);
}

TEST(SphereMatching, SegmentationKeepsPairsWithinMatchedParts) {
    // Two separately converted hands (different grids): with segmentation (thesis 6.3.2)
    // the spheres of each part of A go to one part of B.
    FitOptions fo;
    fo.count = 200;
    fo.measure = false;
    const SphereSet a = fit_spheres(hand_mesh(), dense_hand(), fo).spheres;
    const SphereSet b = fitted_spheres(hand_mesh(), 64, 200);
    const SphereParts pa = segment_spheres(a), pb = segment_spheres(b);
    ASSERT_GE(pa.count, 5u);
    ASSERT_GE(pb.count, 5u);
    auto consistency = [&](const SphereMatch& m) {
        // For each part of A, the share of its pairs going to its most frequent part of B.
        std::vector<std::vector<int>> count(pa.count, std::vector<int>(pb.count, 0));
        for (const auto& p : m.pairs) ++count[pa.part[p[0]]][pb.part[p[1]]];
        int kept = 0;
        for (const auto& row : count) kept += *std::max_element(row.begin(), row.end());
        return double(kept) / double(m.pairs.size());
    };
    MatchOptions o;
    const double without = consistency(match_spheres(a, b, o));
    o.segmentation = true;
    const SphereMatch guided = match_spheres(a, b, o);
    const double with = consistency(guided);
    EXPECT_GE(with, without);
    EXPECT_GE(with, 0.9);
    std::printf("    pairs within one part: %.1f%% without segmentation, %.1f%% with (%u and %u parts)\n",
                100 * without, 100 * with, pa.count, pb.count);
}

TEST(SphereMatching, CollinearSetMatchesItsShiftedCopyAtDistanceZero) {
    // The shift rounds the centres off their line; the features used to pick up neighbours
    // from the slivers that made, and the copy matched at about 0.2.
    const SphereSet a = test::collinear_spheres(400, 12);
    SphereSet b = a;
    b.centers = b.centers.rowwise() + Eigen::RowVector3d(0.5, 0.3, -0.2);
    const SphereMatch m = match_spheres(a, b);
    EXPECT_LT(m.shape_distance, 1e-12);
    for (std::size_t k = 0; k < m.pairs.size(); ++k) EXPECT_EQ(m.pairs[k][0], m.pairs[k][1]);
}

TEST(SphereMatching, CarriedCandidatesGiveTheSameOptimum) {
    // Registration's rounds start each matching from the last one's graph and duals; the
    // certificate still runs over all pairs, so the optimum is the one found from scratch.
    // A line against a cube (a dense graph) and the hand against itself (a sparse one),
    // starting from the carried solution always (warm_above 0) and by default (only on
    // graphs of over 100 pairs a row).
    std::mt19937 rng(1);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<Vec3> line, cube;
    for (int i = 0; i < 400; ++i) {
        line.push_back(10 * u(rng) * Vec3(1, 2, 3).normalized());
        cube.emplace_back(10 * u(rng), 10 * u(rng), 10 * u(rng));
    }
    const SphereSet a = make_sphere_set(line, std::vector<double>(400, 0.2));
    const SphereSet cubic = make_sphere_set(cube, std::vector<double>(400, 0.3));
    const SphereSet hand = fitted_spheres(hand_mesh(), 48, 150);
    for (const auto& [x, y, warm_above] :
         {std::tuple{&a, &cubic, 0}, std::tuple{&a, &cubic, 100}, std::tuple{&hand, &hand, 0}}) {
        const MatchModel ma = prepare_match_model(*x), mb = prepare_match_model(*y);
        MatchOptions o;
        o.weights = {1.0, 0.0, 0.0};
        MatchCandidates carry;
        carry.warm_above = std::size_t(warm_above);
        Eigen::Matrix4d t = match_models(ma, mb, o).alignment;
        for (int round = 0; round < 4; ++round) {
            const SphereMatch warm = match_models_in_frame(ma, mb, t, o, &carry);
            const SphereMatch cold = match_models_in_frame(ma, mb, t, o);
            EXPECT_NEAR(warm.optimal_cost, cold.optimal_cost, 1e-9 * (1 + cold.optimal_cost)) << round;
            EXPECT_FALSE(carry.pairs.empty());
            Eigen::Matrix4d step = Eigen::Matrix4d::Identity();
            step.topLeftCorner<3, 3>() = Eigen::AngleAxisd(0.02, Vec3(0, 0, 1)).toRotationMatrix();
            t = step * t;
        }
    }
}
