// Exact label parity with scikit-learn's DBSCAN on generated inputs: blobs, noise, duplicates, identical
// points, lattices with ties at exactly eps (binary-representable and not), chains, weighted 3D/4D features.
#include <catch2/catch.hpp>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "usvt/cluster/dbscan.hpp"

namespace {

namespace fs = std::filesystem;
using usvt::cluster::DbscanParams;
using usvt::cluster::FeatureMatrix;
using usvt::cluster::NeighbourSearch;

struct ParityCase {
  std::string kind;
  double eps = 1.0;
  std::size_t min_samples = 5;
  std::size_t dims = 3;
  std::vector<double> weights;
  std::vector<double> raw;  // n x dims
};

// Platform-independent draws (std distributions differ between standard libraries).
class Draw {
 public:
  explicit Draw(std::uint64_t seed) : rng_(seed) {}
  double uniform() { return static_cast<double>(rng_() >> 11U) * (1.0 / 9007199254740992.0); }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  std::size_t index(std::size_t n) { return static_cast<std::size_t>(rng_() % n); }
  double bell() { return (uniform() + uniform() + uniform() + uniform() - 2.0) * 1.7; }

 private:
  std::mt19937_64 rng_;
};

ParityCase blobs(Draw& d, std::size_t n, std::size_t dims) {
  ParityCase c;
  c.kind = "blobs";
  c.dims = dims;
  c.eps = d.uniform(0.3, 2.5);
  c.min_samples = 1 + d.index(10);
  c.weights.assign(dims, 1.0);
  if (d.index(2) == 0) {
    c.weights[2] = 0.5;
    if (dims == 4) c.weights[3] = 0.25;
  }
  const std::size_t blob_count = 1 + d.index(8);
  std::vector<double> centres(blob_count * dims);
  for (double& v : centres)
    v = d.uniform(-40.0, 40.0);
  for (std::size_t i = 0; i < n; ++i) {
    const bool noise = d.uniform() < 0.2;
    const std::size_t b = d.index(blob_count);
    for (std::size_t k = 0; k < dims; ++k) {
      // float32 values, as radar points carry them
      const double v = noise ? d.uniform(-60.0, 60.0) : centres[b * dims + k] + d.bell() * c.eps;
      c.raw.push_back(static_cast<double>(static_cast<float>(v)));
    }
    if (d.uniform() < 0.05 && i + 1 < n) {  // an exact duplicate
      for (std::size_t k = 0; k < dims; ++k)
        c.raw.push_back(c.raw[c.raw.size() - dims]);
      ++i;
    }
  }
  return c;
}

// Points on a lattice of step `step`, eps a multiple of the step: many pairs at exactly eps.
ParityCase lattice(Draw& d, std::size_t n, double step, std::size_t eps_steps, std::size_t dims) {
  ParityCase c;
  c.kind = "lattice";
  c.dims = dims;
  c.eps = step * static_cast<double>(eps_steps);
  c.min_samples = 1 + d.index(8);
  c.weights.assign(dims, 1.0);
  const std::size_t side = 3 + d.index(8);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t k = 0; k < dims; ++k) {
      const double cells = static_cast<double>(k == 2 ? d.index(3) : d.index(side));
      c.raw.push_back(cells * step + (step == 0.1 ? 0.0 : 0.0));
    }
  }
  return c;
}

// A chain at exactly eps spacing with side branches: core/border ties between neighbouring clusters.
ParityCase chain(Draw& d, std::size_t n, double eps) {
  ParityCase c;
  c.kind = "chain";
  c.eps = eps;
  c.min_samples = 2 + d.index(4);
  c.weights = {1.0, 1.0, 1.0};
  double x = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t gap = d.index(3);  // 0: duplicate, 1: eps, 2: 2 eps (break)
    x += static_cast<double>(gap) * eps;
    c.raw.insert(c.raw.end(), {x, d.index(4) == 0 ? eps : 0.0, 0.0});
  }
  return c;
}

ParityCase identical(std::size_t n, std::size_t min_samples) {
  ParityCase c;
  c.kind = "identical";
  c.eps = 0.5;
  c.min_samples = min_samples;
  c.weights = {1.0, 1.0, 1.0};
  for (std::size_t i = 0; i < n; ++i)
    c.raw.insert(c.raw.end(), {3.25, -1.5, 0.75});
  return c;
}

std::vector<ParityCase> make_cases() {
  Draw d(20240611);
  std::vector<ParityCase> cases;
  const std::size_t small_sizes[] = {1, 2, 3, 5, 8, 11, 12, 13, 20, 31, 61, 62, 100};
  for (int rep = 0; rep < 6; ++rep) {
    for (const std::size_t n : small_sizes) {
      cases.push_back(blobs(d, n, 3));
      cases.push_back(blobs(d, n, 4));
      cases.push_back(lattice(d, n, 1.0, 1, 3));
      cases.push_back(lattice(d, n, 0.25, 2, 3));
      cases.push_back(lattice(d, n, 0.1, 1 + d.index(3), 3));  // 0.1 is not binary-representable
      cases.push_back(lattice(d, n, 0.3, 1, 4));
      cases.push_back(chain(d, n, 0.5));
      cases.push_back(chain(d, n, 0.1));
    }
  }
  const std::size_t larger_sizes[] = {300, 1000, 4000};
  for (const std::size_t n : larger_sizes) {
    for (int rep = 0; rep < 3; ++rep) {
      cases.push_back(blobs(d, n, 3));
      cases.push_back(blobs(d, n, 4));
      cases.push_back(lattice(d, n, 0.1, 1, 3));
      cases.push_back(lattice(d, n, 0.5, 1, 3));
      cases.push_back(chain(d, n, 0.1));
    }
  }
  cases.push_back(blobs(d, 20000, 3));
  for (const std::size_t n : {1, 5, 11, 12, 40}) {
    cases.push_back(identical(n, 1));
    cases.push_back(identical(n, n));
    cases.push_back(identical(n, n + 1));
  }
  return cases;
}

FeatureMatrix weighted(const ParityCase& c) {
  FeatureMatrix f;
  f.dims = c.dims;
  f.values.resize(c.raw.size());
  for (std::size_t i = 0; i < c.raw.size(); ++i)
    f.values[i] = c.raw[i] * c.weights[i % c.dims];
  return f;
}

std::string find_sklearn_python() {
  std::vector<std::string> candidates;
  if (const char* env = std::getenv("USVT_PYTHON")) candidates.emplace_back(env);
  candidates.emplace_back("python3");
  candidates.emplace_back(
      "/usr/bin/python3");  // distribution Python (python3-sklearn) behind a version manager
  for (const std::string& python : candidates) {
    const std::string probe = python + " -c \"import sklearn.cluster\" > /dev/null 2>&1";
    if (std::system(probe.c_str()) == 0) return python;
  }
  return {};
}

std::vector<int> read_labels(const fs::path& path) {
  std::ifstream in(path);
  std::vector<int> labels;
  int v = 0;
  while (in >> v)
    labels.push_back(v);
  return labels;
}

}  // namespace

TEST_CASE("labels equal scikit-learn's DBSCAN exactly, numbering included", "[cluster][dbscan][sklearn]") {
  const std::string python = find_sklearn_python();
  if (python.empty()) {
    WARN("SKIPPED: scikit-learn is not importable (install python3-sklearn); DBSCAN parity not checked");
    return;
  }
  const std::vector<ParityCase> cases = make_cases();
  const fs::path dir = fs::temp_directory_path() / ("usvt_dbscan_parity_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const ParityCase& c = cases[i];
    char name[32];
    std::snprintf(name, sizeof name, "case_%05zu.txt", i);
    std::FILE* out = std::fopen((dir / name).c_str(), "w");
    REQUIRE(out != nullptr);
    std::fprintf(out, "%.17g %zu %zu", c.eps, c.min_samples, c.dims);
    for (const double w : c.weights)
      std::fprintf(out, " %.17g", w);
    std::fprintf(out, "\n");
    for (std::size_t r = 0; r * c.dims < c.raw.size(); ++r) {
      for (std::size_t k = 0; k < c.dims; ++k)
        std::fprintf(out, k == 0 ? "%.17g" : " %.17g", c.raw[r * c.dims + k]);
      std::fprintf(out, "\n");
    }
    std::fclose(out);
  }
  const std::string script = std::string(USVT_SOURCE_DIR) + "/tests/unit/cluster/sklearn_dbscan.py";
  const std::string command = python + " " + script + " " + dir.string();
  REQUIRE(std::system(command.c_str()) == 0);

  std::size_t compared = 0;
  std::size_t tree_cases = 0;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const ParityCase& c = cases[i];
    char name[32];
    std::snprintf(name, sizeof name, "case_%05zu.labels", i);
    const std::vector<int> expected = read_labels(dir / name);
    const FeatureMatrix f = weighted(c);
    const DbscanParams params{c.eps, c.min_samples};
    const auto result = usvt::cluster::dbscan(f, params);
    INFO("case " << i << " (" << c.kind << ", n=" << f.rows() << ", dims=" << c.dims << ", eps=" << c.eps
                 << ", min_samples=" << c.min_samples << ", search=" << static_cast<int>(result.search)
                 << ")");
    REQUIRE(result.labels == expected);
    if (f.rows() >= 12) {
      // The tree replica alone must agree too (the grid hands over to it on borderline inputs).
      const auto tree = usvt::cluster::dbscan_with(f, params, NeighbourSearch::kSklearnKdTree);
      REQUIRE(tree.labels == expected);
      if (result.search == NeighbourSearch::kSklearnKdTree) ++tree_cases;
    }
    ++compared;
  }
  CHECK(compared == cases.size());
  CHECK(tree_cases > 0);  // borderline inputs really were exercised
  fs::remove_all(dir);
}
