#include "usvt/geometry/assignment.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

namespace usvt::geometry {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace

Status LinearSumAssignmentSolver::solve(const double* cost, int rows, int cols, bool maximize,
                                        Assignment& out) {
  out.row_indices.clear();
  out.col_indices.clear();
  if (rows < 0 || cols < 0) {
    return error(StatusCode::kInvalidArgument, "linear sum assignment: negative matrix shape " +
                                                   std::to_string(rows) + "x" + std::to_string(cols));
  }
  if (rows == 0 || cols == 0) return Status::ok();
  if (cost == nullptr) {
    return error(StatusCode::kInvalidArgument, "linear sum assignment: null cost matrix of shape " +
                                                   std::to_string(rows) + "x" + std::to_string(cols));
  }

  // Solve with at least as many columns as rows: a tall matrix is transposed, as scipy does.
  const bool transpose = cols < rows;
  const int nr = transpose ? cols : rows;
  const int nc = transpose ? rows : cols;
  const auto total = static_cast<std::size_t>(nr) * static_cast<std::size_t>(nc);
  const double* c = cost;
  if (transpose || maximize) {
    transposed_.resize(total);
    if (transpose) {
      for (int i = 0; i < rows; ++i) {
        for (int j = 0; j < cols; ++j) {
          transposed_[static_cast<std::size_t>(j) * static_cast<std::size_t>(rows) +
                      static_cast<std::size_t>(i)] =
              cost[static_cast<std::size_t>(i) * static_cast<std::size_t>(cols) +
                   static_cast<std::size_t>(j)];
        }
      }
    } else {
      std::copy(cost, cost + total, transposed_.begin());
    }
    if (maximize) {
      for (double& x : transposed_)
        x = -x;
    }
    c = transposed_.data();
  }
  for (std::size_t k = 0; k < total; ++k) {
    if (std::isnan(c[k]) || c[k] == -kInf) {
      return error(StatusCode::kInvalidArgument,
                   "linear sum assignment: cost matrix contains invalid numeric "
                   "entries (NaN or " +
                       std::string(maximize ? "+inf" : "-inf") + ")");
    }
  }

  const auto nr_size = static_cast<std::size_t>(nr);
  const auto nc_size = static_cast<std::size_t>(nc);
  u_.assign(nr_size, 0.0);
  v_.assign(nc_size, 0.0);
  shortest_path_costs_.assign(nc_size, kInf);
  path_.assign(nc_size, -1);
  col4row_.assign(nr_size, -1);
  row4col_.assign(nc_size, -1);
  remaining_.resize(nc_size);
  row_visited_.resize(nr_size);
  col_visited_.resize(nc_size);

  double* const u = u_.data();
  double* const v = v_.data();
  double* const spc = shortest_path_costs_.data();
  int* const path = path_.data();
  int* const col4row = col4row_.data();
  int* const row4col = row4col_.data();
  int* const remaining = remaining_.data();

  for (int cur_row = 0; cur_row < nr; ++cur_row) {
    // Shortest augmenting path from cur_row (Dijkstra over reduced costs).
    double min_val = 0.0;
    int num_remaining = nc;
    for (int it = 0; it < nc; ++it)
      remaining[it] = nc - it - 1;  // reverse order: constant matrix -> identity
    std::fill(row_visited_.begin(), row_visited_.end(), 0);
    std::fill(col_visited_.begin(), col_visited_.end(), 0);
    std::fill(shortest_path_costs_.begin(), shortest_path_costs_.end(), kInf);

    int i = cur_row;
    int sink = -1;
    while (sink == -1) {
      int index = -1;
      double lowest = kInf;
      row_visited_[static_cast<std::size_t>(i)] = 1;
      const double* cost_row = c + static_cast<std::size_t>(i) * nc_size;
      const double u_i = u[i];
      for (int it = 0; it < num_remaining; ++it) {
        const int j = remaining[it];
        // Same operation order as scipy: ((min_val + cost) - u_i) - v_j.
        const double r = min_val + cost_row[j] - u_i - v[j];
        if (r < spc[j]) {
          path[j] = i;
          spc[j] = r;
        }
        // Among equal costs prefer a column that is still free: it ends the search.
        if (spc[j] < lowest || (spc[j] == lowest && row4col[j] == -1)) {
          lowest = spc[j];
          index = it;
        }
      }
      min_val = lowest;
      if (min_val == kInf) {
        return error(StatusCode::kInvalidArgument, "linear sum assignment: cost matrix is infeasible");
      }
      const int j = remaining[index];
      if (row4col[j] == -1) {
        sink = j;
      } else {
        i = row4col[j];
      }
      col_visited_[static_cast<std::size_t>(j)] = 1;
      remaining[index] = remaining[--num_remaining];
    }

    // Dual update.
    u[cur_row] += min_val;
    for (int r = 0; r < nr; ++r) {
      if (row_visited_[static_cast<std::size_t>(r)] != 0 && r != cur_row) u[r] += min_val - spc[col4row[r]];
    }
    for (int j = 0; j < nc; ++j) {
      if (col_visited_[static_cast<std::size_t>(j)] != 0) v[j] -= min_val - spc[j];
    }

    // Augment along the path back to cur_row.
    int j = sink;
    while (true) {
      const int r = path[j];
      row4col[j] = r;
      std::swap(col4row[r], j);
      if (r == cur_row) break;
    }
  }

  out.row_indices.resize(nr_size);
  out.col_indices.resize(nr_size);
  if (transpose) {
    // Solved rows are original columns; report pairs ordered by original row (distinct, so any sort is
    // stable).
    remaining_.resize(nr_size);
    std::iota(remaining_.begin(), remaining_.end(), 0);
    std::sort(remaining_.begin(), remaining_.end(),
              [this](int a, int b) { return col4row_[a] < col4row_[b]; });
    for (std::size_t k = 0; k < nr_size; ++k) {
      const int solved_row = remaining_[k];
      out.row_indices[k] = col4row_[static_cast<std::size_t>(solved_row)];
      out.col_indices[k] = solved_row;
    }
  } else {
    for (std::size_t k = 0; k < nr_size; ++k) {
      out.row_indices[k] = static_cast<int>(k);
      out.col_indices[k] = col4row_[k];
    }
  }
  return Status::ok();
}

Expected<Assignment> solve_linear_sum_assignment(const double* cost, int rows, int cols, bool maximize) {
  LinearSumAssignmentSolver solver;
  Assignment result;
  Status status = solver.solve(cost, rows, cols, maximize, result);
  if (!status.is_ok()) return status;
  return result;
}

Expected<Assignment> solve_linear_sum_assignment(const std::vector<double>& cost, int rows, int cols,
                                                 bool maximize) {
  if (rows < 0 || cols < 0 ||
      cost.size() !=
          static_cast<std::size_t>(rows < 0 ? 0 : rows) * static_cast<std::size_t>(cols < 0 ? 0 : cols)) {
    return error(StatusCode::kInvalidArgument, "linear sum assignment: " + std::to_string(cost.size()) +
                                                   " values do not form a " + std::to_string(rows) + "x" +
                                                   std::to_string(cols) + " matrix");
  }
  return solve_linear_sum_assignment(cost.data(), rows, cols, maximize);
}

}  // namespace usvt::geometry
