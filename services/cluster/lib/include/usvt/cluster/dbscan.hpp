#pragma once
// DBSCAN with scikit-learn's exact semantics (sklearn.cluster.DBSCAN, metric "euclidean", algorithm "auto").
//
// Definition reproduced here:
//   - N(i) = every point j (i itself included) whose Euclidean distance to i is <= eps;
//   - i is core if |N(i)| >= min_samples;
//   - clusters are grown from the unlabelled core points in index order, so cluster k is the one whose
//     lowest-index core point is the k-th seed; a cluster absorbs every point in N(p) of each of its core
//     points p, which gives a border point reachable from several clusters to the lowest-numbered one;
//   - everything else is noise, label -1.
// "distance <= eps" is decided with the same floating-point operations sklearn uses, so borderline inputs
// (points at exactly eps) give sklearn's labels too: below 12 points sklearn takes its brute-force path
// (|x|^2 - 2 x.y + |y|^2), from 12 points its KD-tree (squared distance against eps^2, plus whole-node
// acceptance on the square-rooted node bound). See docs/cluster.md.

#include <cstddef>
#include <cstdint>
#include <vector>

namespace usvt::cluster {

// Row-major n x dims matrix of (already weighted) features. dims is 1..4.
struct FeatureMatrix {
  std::size_t dims = 3;
  std::vector<double> values;

  [[nodiscard]] std::size_t rows() const { return dims == 0 ? 0 : values.size() / dims; }
  [[nodiscard]] const double* row(std::size_t i) const { return values.data() + i * dims; }
};

struct DbscanParams {
  double eps = 1.0;             // neighbourhood radius in feature units, > 0
  std::size_t min_samples = 5;  // neighbourhood size (point itself included) that makes a point core, >= 1
};

// Which neighbour search produced the result (all give the same labels; the choice is about speed).
enum class NeighbourSearch : std::uint8_t {
  kNone,           // empty input
  kSmallBrute,     // n < 12: sklearn's brute-force rule
  kGrid,           // eps-cell grid; used when no pair lies within a few ulps of eps
  kSklearnKdTree,  // replica of sklearn's KD-tree (leaf size 30); used for borderline inputs
};

struct DbscanResult {
  std::vector<int> labels;         // per input row, -1 = noise, clusters 0..num_clusters-1
  std::vector<std::uint8_t> core;  // 1 if the row is a core point
  int num_clusters = 0;
  NeighbourSearch search = NeighbourSearch::kNone;
};

// Inputs must be finite (drop NaN/inf first) and params valid (eps > 0, min_samples >= 1); violations yield
// all points labelled noise and search == kNone. Memory: O(n) (pairs within eps are kept only up to a
// budget of 16 per point, beyond it they are recomputed).
[[nodiscard]] DbscanResult dbscan(const FeatureMatrix& features, const DbscanParams& params);

// Forces one neighbour search (for tests and benchmarks). kGrid falls back to kSklearnKdTree on borderline
// pairs or on coordinates too spread for the cell hash; kSmallBrute is honoured for any n (it is O(n^2)).
[[nodiscard]] DbscanResult dbscan_with(const FeatureMatrix& features, const DbscanParams& params,
                                       NeighbourSearch search);

}  // namespace usvt::cluster
