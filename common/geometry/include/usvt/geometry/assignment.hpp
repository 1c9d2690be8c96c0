#pragma once
// Linear sum assignment with the exact tie behaviour of scipy.optimize.linear_sum_assignment (scipy 1.10).
//
// The algorithm is the shortest augmenting path method of Crouse (IEEE TAES 52(4), 2016), run the way scipy
// runs it, so that matrices with equal-cost alternatives get the same pairs as scipy:
//   - a matrix with more rows than columns is solved transposed;
//   - rows are augmented in order 0..n-1; the scan over columns visits the remaining columns in the order of
//   a list
//     filled in reverse (n-1..0) and compacted by moving its last entry into each removed slot;
//   - among columns with the same shortest path cost the first one found wins, unless a later one is still
//     unassigned and the current one is not;
//   - the pairs are returned sorted by row.
// Floating-point arithmetic follows the same order of operations, so results agree bit for bit.
// Time O(min(r,c)^2 * max(r,c)); a reused LinearSumAssignmentSolver does not allocate once its buffers have
// grown.

#include <vector>

#include "usvt/common/status.hpp"

namespace usvt::geometry {

// The optimal pairs: row_indices[k] is assigned col_indices[k]; min(rows, cols) pairs, sorted by row.
struct Assignment {
  std::vector<int> row_indices;
  std::vector<int> col_indices;
};

// A solver that keeps its work buffers between calls (use one per thread).
class LinearSumAssignmentSolver {
 public:
  // Solves the problem for the row-major `rows` x `cols` matrix `cost` and writes the pairs to `out`.
  // maximize: find the assignment of largest total instead of smallest.
  // Errors (kInvalidArgument): negative dimensions; a null `cost` with a non-empty shape; an entry that is
  // NaN or -inf (+inf when maximizing), as scipy rejects them; an infeasible matrix (no complete assignment
  // avoids +inf). An empty shape (rows or cols 0) gives an empty assignment. On error `out` is left empty.
  [[nodiscard]] Status solve(const double* cost, int rows, int cols, bool maximize, Assignment& out);

 private:
  std::vector<double> transposed_;
  std::vector<double> u_;
  std::vector<double> v_;
  std::vector<double> shortest_path_costs_;
  std::vector<int> path_;
  std::vector<int> col4row_;
  std::vector<int> row4col_;
  std::vector<int> remaining_;
  std::vector<char> row_visited_;  // rows reached by the current search
  std::vector<char> col_visited_;  // columns settled by the current search
};

// One-shot convenience: same semantics as LinearSumAssignmentSolver::solve.
[[nodiscard]] Expected<Assignment> solve_linear_sum_assignment(const double* cost, int rows, int cols,
                                                               bool maximize = false);

// Same, for a row-major matrix held in a vector; its size must be rows * cols.
[[nodiscard]] Expected<Assignment> solve_linear_sum_assignment(const std::vector<double>& cost, int rows,
                                                               int cols, bool maximize = false);

}  // namespace usvt::geometry
