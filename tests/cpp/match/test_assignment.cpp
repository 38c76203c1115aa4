// Sparse exact assignment: against brute force, dual certificate, infeasibility, warm start.
#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <random>

#include "uos/match/internal/assignment.h"
#include "uos/core/error.h"

using namespace uos;

namespace {

/// Minimum over injective row -> column maps of the summed cost (inf when none), by enumeration.
double brute_force(int rows, int cols, const std::vector<double>& cost /* inf = no edge */) {
    double best = std::numeric_limits<double>::infinity();
    std::vector<char> used(std::size_t(cols), 0);
    std::function<void(int, double)> rec = [&](int r, double acc) {
        if (acc >= best) return;
        if (r == rows) {
            best = acc;
            return;
        }
        for (int c = 0; c < cols; ++c)
            if (!used[std::size_t(c)] && std::isfinite(cost[std::size_t(r * cols + c)])) {
                used[std::size_t(c)] = 1;
                rec(r + 1, acc + cost[std::size_t(r * cols + c)]);
                used[std::size_t(c)] = 0;
            }
    };
    rec(0, 0.0);
    return best;
}

std::vector<AssignmentEdge> edges_of(int rows, int cols, const std::vector<double>& cost) {
    std::vector<AssignmentEdge> e;
    for (int r = 0; r < rows; ++r)
        for (int c = 0; c < cols; ++c)
            if (std::isfinite(cost[std::size_t(r * cols + c)]))
                e.push_back({std::uint32_t(r), std::uint32_t(c), cost[std::size_t(r * cols + c)]});
    return e;
}

}  // namespace

TEST(Assignment, MatchesBruteForceOnRandomSparseRectangularProblems) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    int feasible = 0, infeasible = 0;
    for (int trial = 0; trial < 400; ++trial) {
        const int rows = 1 + int(rng() % 6), cols = rows + int(rng() % 3);
        const double density = 0.3 + 0.7 * u(rng);
        std::vector<double> cost(std::size_t(rows * cols), std::numeric_limits<double>::infinity());
        for (auto& x : cost)
            if (u(rng) < density) x = std::floor(10 * u(rng)) / 2;  // ties on purpose
        const double best = brute_force(rows, cols, cost);
        const auto edges = edges_of(rows, cols, cost);
        const Assignment a = solve_assignment(std::uint32_t(rows), std::uint32_t(cols), edges);
        if (!std::isfinite(best)) {
            ++infeasible;
            EXPECT_FALSE(a.ok()) << "trial " << trial;
            // The stuck rows see fewer columns than there are of them (Hall's condition).
            std::vector<char> seen(std::size_t(cols), 0);
            for (const auto r : a.stuck_rows)
                for (const auto& e : edges)
                    if (e.row == r) seen[e.col] = 1;
            EXPECT_LT(std::count(seen.begin(), seen.end(), 1), std::ptrdiff_t(a.stuck_rows.size())) << "trial " << trial;
            continue;
        }
        ++feasible;
        ASSERT_TRUE(a.ok()) << "trial " << trial;
        EXPECT_NEAR(a.cost, best, 1e-12) << "trial " << trial;
        // A valid assignment with the certificate: reduced costs >= 0, tight on assigned
        // edges, column duals <= 0 and 0 on free columns.
        std::vector<int> hits(std::size_t(cols), 0);
        for (int r = 0; r < rows; ++r) {
            const int c = a.col_of_row[std::size_t(r)];
            ASSERT_GE(c, 0);
            ++hits[std::size_t(c)];
            EXPECT_EQ(a.row_of_col[std::size_t(c)], r);
            EXPECT_NEAR(cost[std::size_t(r * cols + c)] - a.row_dual[std::size_t(r)] - a.col_dual[std::size_t(c)], 0.0, 1e-12);
        }
        for (int c = 0; c < cols; ++c) {
            EXPECT_LE(hits[std::size_t(c)], 1);
            EXPECT_LE(a.col_dual[std::size_t(c)], 1e-12);
            if (hits[std::size_t(c)] == 0) EXPECT_EQ(a.col_dual[std::size_t(c)], 0.0);
        }
        for (const auto& e : edges) EXPECT_GE(e.cost - a.row_dual[e.row] - a.col_dual[e.col], -1e-12);
    }
    EXPECT_GT(feasible, 100);
    EXPECT_GT(infeasible, 10);
}

TEST(Assignment, WarmStartAfterAddingEdgesEqualsAFreshSolve) {
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int trial = 0; trial < 200; ++trial) {
        const int n = 3 + int(rng() % 25), k = n + int(rng() % 3);
        std::vector<AssignmentEdge> all, some;
        for (int r = 0; r < n; ++r)
            for (int c = 0; c < k; ++c) all.push_back({std::uint32_t(r), std::uint32_t(c), u(rng)});
        for (const auto& e : all)
            if (u(rng) < 0.3 || e.row == e.col) some.push_back(e);
        Assignment last = solve_assignment(std::uint32_t(n), std::uint32_t(k), some);
        ASSERT_TRUE(last.ok());
        for (int round = 0; round < 3; ++round) {
            for (const auto& e : all)
                if (u(rng) < 0.2) some.push_back(e);
            const Assignment warm = solve_assignment(std::uint32_t(n), std::uint32_t(k), some, &last);
            const Assignment cold = solve_assignment(std::uint32_t(n), std::uint32_t(k), some);
            EXPECT_NEAR(warm.cost, cold.cost, 1e-9) << "trial " << trial << " round " << round;
            last = warm;
        }
    }
}

TEST(Assignment, RejectsBadInput) {
    EXPECT_THROW(solve_assignment(3, 2, {}), Error);
    EXPECT_THROW(solve_assignment(1, 1, {{0, 1, 1.0}}), Error);
    EXPECT_THROW(solve_assignment(1, 1, {{0, 0, -1.0}}), Error);
    EXPECT_THROW(solve_assignment(1, 1, {{0, 0, std::nan("")}}), Error);
    // Duplicate edges keep the cheaper.
    EXPECT_DOUBLE_EQ(solve_assignment(1, 1, {{0, 0, 3.0}, {0, 0, 1.0}}).cost, 1.0);
}
