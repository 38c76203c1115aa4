/// @file assignment.h
/// @brief Exact minimum-cost assignment on a sparse bipartite graph (rows <= columns).
#pragma once
#include <cstdint>
#include <vector>

namespace uos {

/// @brief One allowed pairing and its cost (>= 0).
struct AssignmentEdge {
    std::uint32_t row;
    std::uint32_t col;
    double cost;
};

/// @brief An optimal assignment with the dual certificate of its optimality.
/// For every edge, cost - row_dual[row] - col_dual[col] >= 0 (up to rounding), with
/// equality on assigned edges; col_dual <= 0, and = 0 on unassigned columns. Any other
/// pairing (row, col) with cost >= row_dual[row] + col_dual[col] cannot improve the result.
struct Assignment {
    std::vector<std::int32_t> col_of_row;  ///< every row's column
    std::vector<std::int32_t> row_of_col;  ///< -1 for unassigned columns
    std::vector<double> row_dual;
    std::vector<double> col_dual;
    double cost = 0.0;                     ///< total cost of the assigned edges
    /// When no assignment of every row exists over the edges: the rows of a set that
    /// has too few columns (Hall's condition fails); empty on success.
    std::vector<std::uint32_t> stuck_rows;
    bool ok() const { return stuck_rows.empty(); }
};

/// @brief Assign every row to a distinct column at minimum total cost using only @p edges
/// (successive shortest augmenting paths, Dijkstra with potentials; exact for the given
/// costs). Duplicate edges keep the cheapest.
/// @param warm a previous solution on a subset of these edges (same sizes): its duals and
///        its still-optimal assignments are kept and only the rows they no longer serve
///        are augmented again (falls back to a full solve when that cannot certify).
/// @throws uos::Error when rows > cols, an index is out of range or a cost is negative or
///         not finite. An infeasible graph is not an error: see Assignment::stuck_rows.
Assignment solve_assignment(std::uint32_t rows, std::uint32_t cols,
                            const std::vector<AssignmentEdge>& edges, const Assignment* warm = nullptr);

}  // namespace uos
