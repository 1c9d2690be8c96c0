// The cell grid against the sklearn KD-tree replica on random inputs: every grid layout (z in the key or not,
// 1 to 4 features), duplicates, dense clumps that exceed the stored-pair budget, borderline ties, seeds.
#include <catch2/catch.hpp>

#include <cstdint>
#include <random>
#include <vector>

#include "usvt/cluster/dbscan.hpp"

namespace {

using usvt::cluster::DbscanParams;
using usvt::cluster::DbscanResult;
using usvt::cluster::FeatureMatrix;
using usvt::cluster::NeighbourSearch;

class Draw {
 public:
  explicit Draw(std::uint64_t seed) : rng_(seed) {}
  double uniform(double lo, double hi) {
    return lo + (hi - lo) * (static_cast<double>(rng_() >> 11U) * (1.0 / 9007199254740992.0));
  }
  std::size_t index(std::size_t n) { return static_cast<std::size_t>(rng_() % n); }

 private:
  std::mt19937_64 rng_;
};

struct Shape {
  std::size_t dims;
  double spread[4];  // uniform extent of each feature
};

// Blobs plus uniform clutter, with a share of exact duplicates of earlier rows.
FeatureMatrix random_scan(Draw& d, std::size_t n, const Shape& shape, double eps) {
  FeatureMatrix f;
  f.dims = shape.dims;
  std::vector<double> centre(shape.dims);
  for (std::size_t i = 0; i < n; ++i) {
    if (i > 0 && d.index(10) == 0) {
      const std::size_t copy = d.index(i);
      for (std::size_t k = 0; k < shape.dims; ++k)
        f.values.push_back(f.values[copy * shape.dims + k]);
      continue;
    }
    if (i % 40 == 0) {
      for (std::size_t k = 0; k < shape.dims; ++k)
        centre[k] = d.uniform(0.0, shape.spread[k]);
    }
    const bool clutter = d.index(3) == 0;
    for (std::size_t k = 0; k < shape.dims; ++k) {
      f.values.push_back(clutter ? d.uniform(0.0, shape.spread[k])
                                 : centre[k] + d.uniform(-2.0 * eps, 2.0 * eps));
    }
  }
  return f;
}

void check_same(const FeatureMatrix& f, const DbscanParams& p, NeighbourSearch expected_search) {
  const DbscanResult grid = usvt::cluster::dbscan_with(f, p, NeighbourSearch::kGrid);
  const DbscanResult tree = usvt::cluster::dbscan_with(f, p, NeighbourSearch::kSklearnKdTree);
  CHECK(grid.search == expected_search);
  CHECK(grid.num_clusters == tree.num_clusters);
  CHECK(grid.core == tree.core);
  CHECK(grid.labels == tree.labels);
}

}  // namespace

TEST_CASE("grid labels equal the KD-tree replica on random scans of every grid layout",
          "[cluster][dbscan][grid]") {
  const std::vector<Shape> shapes = {
      {3, {60.0, 40.0, 0.4, 0.0}},   // flat z: two-axis key
      {3, {30.0, 30.0, 30.0, 0.0}},  // three-axis key
      {4, {40.0, 40.0, 10.0, 6.0}},  // velocity feature outside the key
      {4, {50.0, 50.0, 0.2, 3.0}},   // flat z, velocity
      {2, {80.0, 20.0, 0.0, 0.0}},  {1, {200.0, 0.0, 0.0, 0.0}},
  };
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    Draw d(seed * 7919);
    for (const Shape& shape : shapes) {
      const double eps = d.uniform(0.3, 2.0);
      const std::size_t n = 12 + d.index(3000);
      const std::size_t min_samples = 1 + d.index(8);
      INFO("seed " << seed << " dims " << shape.dims << " z spread " << shape.spread[2] << " n " << n
                   << " eps " << eps << " min_samples " << min_samples);
      check_same(random_scan(d, n, shape, eps), {eps, min_samples}, NeighbourSearch::kGrid);
    }
  }
}

TEST_CASE("grid labels equal the KD-tree replica when the pairs within eps exceed the stored budget",
          "[cluster][dbscan][grid]") {
  // Dense clumps: about 150 pairs per point, far beyond the 16 per point kept, so most cells are scanned
  // again for union and border assignment.
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    Draw d(seed);
    FeatureMatrix f;
    f.dims = 3;
    for (int i = 0; i < 4000; ++i) {
      const double cx = 10.0 * static_cast<double>(i % 7);
      const double cz = seed == 2 ? 10.0 * static_cast<double>(i % 3) : 0.0;
      f.values.insert(f.values.end(),
                      {cx + d.uniform(0.0, 1.2), d.uniform(0.0, 1.2), cz + d.uniform(0.0, 0.5)});
      if (i % 50 == 0) f.values.insert(f.values.end(), {cx + 1.5, 0.6, cz});  // bridge / border candidates
    }
    INFO("seed " << seed);
    check_same(f, {1.0, 200}, NeighbourSearch::kGrid);
    check_same(f, {1.0, 5}, NeighbourSearch::kGrid);
  }
}

TEST_CASE("grid hands pairs at exactly eps to the KD-tree replica", "[cluster][dbscan][grid]") {
  // A lattice with step eps: every lattice neighbour is a borderline pair.
  FeatureMatrix f;
  f.dims = 3;
  for (int i = 0; i < 400; ++i)
    f.values.insert(f.values.end(), {0.3 * (i % 20), 0.3 * (i / 20), 0.0});
  check_same(f, {0.3, 5}, NeighbourSearch::kSklearnKdTree);
  // The same lattice with eps off the step by far more than the borderline window stays on the grid.
  check_same(f, {0.3 * (1.0 + 1e-9), 5}, NeighbourSearch::kGrid);
}

TEST_CASE("grid border points reachable from two clusters take the lower-numbered one on random scans",
          "[cluster][dbscan][grid]") {
  // Pairs of groups (6 points 0.13 apart, all core at min_samples 6) 3 apart with a point between them that
  // reaches only the nearest point of each (3 members, border). Rows are shuffled, so the lower cluster
  // number falls on either side.
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    Draw d(seed * 31);
    FeatureMatrix f;
    f.dims = 3;
    for (int g = 0; g < 60; ++g) {
      const double x = 10.0 * g;
      const double y = d.uniform(-50.0, 50.0);
      for (int k = 0; k < 6; ++k) {
        f.values.insert(f.values.end(), {x - 0.13 * k, y, 0.0});
        f.values.insert(f.values.end(), {x + 3.0 + 0.13 * k, y, 0.0});
      }
      f.values.insert(f.values.end(), {x + 1.5, y + d.uniform(-0.2, 0.2), 0.0});
    }
    const std::size_t n = f.rows();
    for (std::size_t i = n - 1; i > 0; --i) {
      const std::size_t j = d.index(i + 1);
      for (std::size_t k = 0; k < 3; ++k)
        std::swap(f.values[i * 3 + k], f.values[j * 3 + k]);
    }
    INFO("seed " << seed);
    const DbscanParams params{1.6, 6};
    check_same(f, params, NeighbourSearch::kGrid);
    const DbscanResult result = usvt::cluster::dbscan(f, params);
    CHECK(result.num_clusters == 120);
    std::size_t border = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (result.core[i] == 0 && result.labels[i] != -1) ++border;
    }
    CHECK(border == 60);
  }
}
