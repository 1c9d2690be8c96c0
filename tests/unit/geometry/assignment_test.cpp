#include <catch2/catch.hpp>

#include <algorithm>
#include <limits>
#include <vector>

#include "usvt/geometry/assignment.hpp"

namespace {

using usvt::geometry::Assignment;
using usvt::geometry::LinearSumAssignmentSolver;
using usvt::geometry::solve_linear_sum_assignment;

constexpr double kInf = std::numeric_limits<double>::infinity();

Assignment solved(const std::vector<double>& cost, int rows, int cols, bool maximize = false) {
  auto result = solve_linear_sum_assignment(cost, rows, cols, maximize);
  REQUIRE(result.has_value());
  return *result;
}

}  // namespace

TEST_CASE("a constant matrix is assigned to the identity", "[geometry][assignment]") {
  const Assignment a = solved(std::vector<double>(9, 0.0), 3, 3);
  CHECK(a.row_indices == std::vector<int>{0, 1, 2});
  CHECK(a.col_indices == std::vector<int>{0, 1, 2});
}

TEST_CASE("a square matrix gets its minimum-cost assignment", "[geometry][assignment]") {
  const Assignment a = solved({4, 1, 3, 2, 0, 5, 3, 2, 2}, 3, 3);
  CHECK(a.row_indices == std::vector<int>{0, 1, 2});
  CHECK(a.col_indices == std::vector<int>{1, 0, 2});  // 1 + 2 + 2 = 5
}

TEST_CASE("a tall matrix is solved transposed and reported sorted by row", "[geometry][assignment]") {
  // scipy picks rows 0 and 2 here; a solver that does not transpose picks rows 0 and 1 or 1 and 2.
  const Assignment a = solved({1, 1, 1, 1, 0, 1}, 3, 2);
  CHECK(a.row_indices == std::vector<int>{0, 2});
  CHECK(a.col_indices == std::vector<int>{1, 0});
}

TEST_CASE("a wide matrix with ties keeps the leftmost free columns", "[geometry][assignment]") {
  const Assignment a = solved({1, 1, 1, 1, 1, 1}, 2, 3);
  CHECK(a.row_indices == std::vector<int>{0, 1});
  CHECK(a.col_indices == std::vector<int>{0, 1});
}

TEST_CASE("maximize finds the largest total", "[geometry][assignment]") {
  const Assignment a = solved({1, 2, 2, 4, 3, 6}, 3, 2, true);
  CHECK(a.row_indices == std::vector<int>{1, 2});
  CHECK(a.col_indices == std::vector<int>{0, 1});
}

TEST_CASE("infinite entries are avoided when a finite assignment exists", "[geometry][assignment]") {
  const Assignment a = solved({kInf, 1, 1, kInf}, 2, 2);
  CHECK(a.col_indices == std::vector<int>{1, 0});
}

TEST_CASE("an infeasible matrix is an error", "[geometry][assignment]") {
  auto result = solve_linear_sum_assignment(std::vector<double>{kInf, kInf, 1, 2}, 2, 2);
  REQUIRE_FALSE(result.has_value());
  CHECK(result.status().code() == usvt::StatusCode::kInvalidArgument);
  CHECK_THAT(result.status().message(), Catch::Contains("infeasible"));
}

TEST_CASE("NaN and -inf entries are rejected, +inf too when maximizing", "[geometry][assignment]") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  CHECK_FALSE(solve_linear_sum_assignment(std::vector<double>{nan, 1, 1, 2}, 2, 2).has_value());
  CHECK_FALSE(solve_linear_sum_assignment(std::vector<double>{-kInf, 1, 1, 2}, 2, 2).has_value());
  CHECK_FALSE(solve_linear_sum_assignment(std::vector<double>{kInf, 1, 1, 2}, 2, 2, true).has_value());
}

TEST_CASE("an empty matrix gives an empty assignment", "[geometry][assignment]") {
  CHECK(solved({}, 0, 4).row_indices.empty());
  CHECK(solved({}, 3, 0).col_indices.empty());
}

TEST_CASE("a matrix whose size does not match its shape is rejected", "[geometry][assignment]") {
  CHECK_FALSE(solve_linear_sum_assignment(std::vector<double>{1, 2, 3}, 2, 2).has_value());
  CHECK_FALSE(solve_linear_sum_assignment(std::vector<double>{}, -1, 2).has_value());
  CHECK_FALSE(solve_linear_sum_assignment(nullptr, 2, 2).has_value());
}

TEST_CASE("a reused solver gives the same answers as fresh ones", "[geometry][assignment]") {
  LinearSumAssignmentSolver solver;
  Assignment reused;
  const std::vector<double> big = {5, 9, 1, 10, 3, 2, 8, 7, 4, 6, 2, 9};  // 4x3
  REQUIRE(solver.solve(big.data(), 4, 3, false, reused).is_ok());
  const Assignment fresh_big = solved(big, 4, 3);
  CHECK(reused.row_indices == fresh_big.row_indices);
  CHECK(reused.col_indices == fresh_big.col_indices);
  const std::vector<double> small = {4, 1, 3, 2, 0, 5, 3, 2, 2};
  REQUIRE(solver.solve(small.data(), 3, 3, false, reused).is_ok());
  CHECK(reused.col_indices == std::vector<int>{1, 0, 2});
}

TEST_CASE("a large random matrix is solved optimally", "[geometry][assignment]") {
  // Compare with brute force on every permutation of a 7x7 matrix from a fixed linear congruential sequence.
  std::vector<double> cost(49);
  unsigned state = 12345U;
  for (double& x : cost) {
    state = state * 1103515245U + 12345U;
    x = static_cast<double>((state >> 16U) % 50U);
  }
  const Assignment a = solved(cost, 7, 7);
  double total = 0;
  for (std::size_t k = 0; k < 7; ++k)
    total += cost[static_cast<std::size_t>(a.row_indices[k] * 7 + a.col_indices[k])];
  std::vector<int> perm = {0, 1, 2, 3, 4, 5, 6};
  double best = kInf;
  do {
    double sum = 0;
    for (std::size_t r = 0; r < 7; ++r)
      sum += cost[r * 7 + static_cast<std::size_t>(perm[r])];
    best = std::min(best, sum);
  } while (std::next_permutation(perm.begin(), perm.end()));
  CHECK(total == best);
}
