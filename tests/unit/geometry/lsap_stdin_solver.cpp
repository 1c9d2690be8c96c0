// Reads cost matrices from stdin and prints the assignment found by usvt::geometry, for the scipy comparison
// test. Input, per problem: "rows cols maximize" then rows*cols numbers (row-major; "inf"/"nan" allowed).
// Output, per problem: one line, either "ok r0 c0 r1 c1 ..." or "error infeasible" / "error invalid".
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "usvt/geometry/assignment.hpp"

int main() {
  usvt::geometry::LinearSumAssignmentSolver solver;
  usvt::geometry::Assignment assignment;
  std::vector<double> cost;
  int rows = 0;
  int cols = 0;
  int maximize = 0;
  char token[64];
  while (std::scanf("%d %d %d", &rows, &cols, &maximize) == 3) {
    cost.resize(static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols));
    for (double& x : cost) {
      if (std::scanf("%63s", token) != 1) {
        std::fprintf(stderr, "truncated matrix\n");
        return 2;
      }
      x = std::strtod(token, nullptr);
    }
    const usvt::Status status = solver.solve(cost.data(), rows, cols, maximize != 0, assignment);
    if (!status.is_ok()) {
      const bool infeasible = status.message().find("infeasible") != std::string::npos;
      std::printf("error %s\n", infeasible ? "infeasible" : "invalid");
      continue;
    }
    std::string line = "ok";
    for (std::size_t k = 0; k < assignment.row_indices.size(); ++k) {
      line +=
          " " + std::to_string(assignment.row_indices[k]) + " " + std::to_string(assignment.col_indices[k]);
    }
    std::printf("%s\n", line.c_str());
  }
  return 0;
}
