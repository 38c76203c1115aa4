// Sparse rectangular assignment by successive shortest augmenting paths.
//
// Rows are added one at a time; each addition runs Dijkstra over reduced costs
// c(i, j) - u_i - v_j (kept >= 0 on every edge) from the new row until it reaches a free
// column, then updates the duals and flips the path (the scheme of Crouse's LSAP, here
// over a sparse graph with a heap). Column duals only ever decrease and free columns are
// never touched, so at the end v <= 0 with v = 0 on free columns: together with reduced
// costs >= 0 and = 0 on assigned edges this is the LP optimality certificate of the
// rectangular problem (min sum c x, every row once, every column at most once).
#include "uos/match/internal/assignment.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <string>

#include "uos/core/error.h"

namespace uos {

Assignment solve_assignment(std::uint32_t rows, std::uint32_t cols, const std::vector<AssignmentEdge>& edges,
                            const Assignment* warm) {
    if (rows > cols)
        throw Error("assignment: " + std::to_string(rows) + " rows but only " + std::to_string(cols) + " columns");
    for (const AssignmentEdge& e : edges) {
        if (e.row >= rows || e.col >= cols)
            throw Error("assignment: edge (" + std::to_string(e.row) + ", " + std::to_string(e.col) + ") out of range");
        if (!(e.cost >= 0.0) || !std::isfinite(e.cost))
            throw Error("assignment: edge (" + std::to_string(e.row) + ", " + std::to_string(e.col) +
                        ") has cost " + std::to_string(e.cost) + " (must be finite and >= 0)");
    }
    // Rows in CSR order, columns sorted, duplicates keeping the cheapest.
    std::vector<AssignmentEdge> sorted = edges;
    std::sort(sorted.begin(), sorted.end(), [](const AssignmentEdge& a, const AssignmentEdge& b) {
        return a.row != b.row ? a.row < b.row : a.col != b.col ? a.col < b.col : a.cost < b.cost;
    });
    sorted.erase(std::unique(sorted.begin(), sorted.end(),
                             [](const AssignmentEdge& a, const AssignmentEdge& b) { return a.row == b.row && a.col == b.col; }),
                 sorted.end());
    std::vector<std::size_t> start(std::size_t(rows) + 1, 0);
    for (const AssignmentEdge& e : sorted) ++start[std::size_t(e.row) + 1];
    for (std::size_t i = 0; i < rows; ++i) start[i + 1] += start[i];

    Assignment out;
    out.col_of_row.assign(rows, -1);
    out.row_of_col.assign(cols, -1);
    out.row_dual.assign(rows, 0.0);
    out.col_dual.assign(cols, 0.0);
    std::vector<double>& u = out.row_dual;
    std::vector<double>& v = out.col_dual;
    std::vector<std::uint32_t> todo;
    if (warm && warm->ok() && warm->col_of_row.size() == rows && warm->row_of_col.size() == cols) {
        // Keep the duals and every assignment whose edge is still tight once each row's
        // dual is lowered to keep all its (new) edges' reduced costs >= 0.
        out.col_of_row = warm->col_of_row;
        out.row_of_col = warm->row_of_col;
        u = warm->row_dual;
        v = warm->col_dual;
        for (std::uint32_t r = 0; r < rows; ++r) {
            double low = u[r], own = std::numeric_limits<double>::infinity();
            for (std::size_t k = start[r]; k < start[std::size_t(r) + 1]; ++k) {
                const double x = sorted[k].cost - v[sorted[k].col];
                low = std::min(low, x);
                if (std::int32_t(sorted[k].col) == out.col_of_row[r]) own = x;
            }
            u[r] = low;
            if (out.col_of_row[r] >= 0 && !(own - low <= 1e-12 * (1.0 + std::abs(low)))) {
                out.row_of_col[std::size_t(out.col_of_row[r])] = -1;
                out.col_of_row[r] = -1;
            }
            if (out.col_of_row[r] < 0) todo.push_back(r);
        }
    } else {
        todo.resize(rows);
        for (std::uint32_t r = 0; r < rows; ++r) todo[r] = r;
    }

    const double inf = std::numeric_limits<double>::infinity();
    std::vector<double> shortest(cols, inf);
    std::vector<std::int32_t> path(cols, -1);
    std::vector<std::uint32_t> seen(cols, 0), done(cols, 0);
    std::vector<std::uint32_t> tree_rows, tree_cols;
    using Item = std::pair<double, std::uint32_t>;
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> heap;

    std::uint32_t stamp = 0;
    for (const std::uint32_t cur : todo) {
        ++stamp;
        tree_rows.clear();
        tree_cols.clear();
        heap = {};
        std::uint32_t i = cur;
        double min_val = 0.0;
        std::int32_t sink = -1;
        while (sink < 0) {
            tree_rows.push_back(i);
            for (std::size_t k = start[i]; k < start[std::size_t(i) + 1]; ++k) {
                const std::uint32_t j = sorted[k].col;
                if (done[j] == stamp) continue;
                const double r = min_val + sorted[k].cost - u[i] - v[j];
                if (seen[j] != stamp || r < shortest[j]) {
                    seen[j] = stamp;
                    shortest[j] = r;
                    path[j] = std::int32_t(i);
                    heap.emplace(r, j);
                }
            }
            std::int32_t next = -1;
            while (!heap.empty()) {
                const auto [d, j] = heap.top();
                heap.pop();
                if (done[j] == stamp || d > shortest[j]) continue;
                next = std::int32_t(j);
                break;
            }
            if (next < 0) {
                // Every column reachable from this tree is taken by a row of the tree.
                out.stuck_rows = tree_rows;
                std::sort(out.stuck_rows.begin(), out.stuck_rows.end());
                return out;
            }
            const std::uint32_t j = std::uint32_t(next);
            done[j] = stamp;
            tree_cols.push_back(j);
            min_val = shortest[j];
            if (out.row_of_col[j] < 0) sink = next;
            else i = std::uint32_t(out.row_of_col[j]);
        }
        u[cur] += min_val;
        for (const std::uint32_t r : tree_rows)
            if (r != cur) u[r] += min_val - shortest[std::size_t(out.col_of_row[r])];
        for (const std::uint32_t c : tree_cols) v[c] -= min_val - shortest[c];
        for (std::int32_t j = sink;;) {
            const std::int32_t r = path[std::size_t(j)];
            out.row_of_col[std::size_t(j)] = r;
            std::swap(out.col_of_row[std::size_t(r)], j);
            if (r == std::int32_t(cur)) break;
        }
    }
    if (warm && rows < cols)
        for (std::uint32_t c = 0; c < cols; ++c)
            if (out.row_of_col[c] < 0 && v[c] != 0.0)  // a freed column kept its price: redo
                return solve_assignment(rows, cols, edges, nullptr);
    for (std::uint32_t r = 0; r < rows; ++r) {
        const std::uint32_t c = std::uint32_t(out.col_of_row[r]);
        const auto first = sorted.begin() + std::ptrdiff_t(start[r]), last = sorted.begin() + std::ptrdiff_t(start[r + 1]);
        const auto it = std::lower_bound(first, last, c, [](const AssignmentEdge& e, std::uint32_t col) { return e.col < col; });
        out.cost += it->cost;
    }
    return out;
}

}  // namespace uos
