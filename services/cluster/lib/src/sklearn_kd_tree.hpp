#pragma once
// Internal: a KD-tree built and queried the way scikit-learn's KDTree (leaf_size 30, Euclidean) does, so that
// a radius query returns exactly sklearn's neighbour set, including its whole-node acceptance on borderline
// pairs.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "usvt/cluster/dbscan.hpp"

namespace usvt::cluster::detail {

class SklearnKdTree {
 public:
  static constexpr std::size_t kLeafSize = 30;  // sklearn.cluster.DBSCAN's default leaf_size

  explicit SklearnKdTree(const FeatureMatrix& features);

  // Rows of N(query) as sklearn's query_radius(r) returns them (order unspecified).
  void radius_query(const double* query, double radius, std::vector<std::uint32_t>& out) const;
  // |N(query)|, stopping early once `enough` is reached.
  [[nodiscard]] std::size_t count_within(const double* query, double radius, std::size_t enough) const;

 private:
  struct Node {
    std::uint32_t begin = 0;
    std::uint32_t end = 0;
    bool leaf = true;
  };
  enum class Verdict { kOutside, kInside, kScanLeaf, kDescend };

  void build(std::size_t node, std::size_t begin, std::size_t end);
  [[nodiscard]] Verdict classify(std::size_t node, const double* query, double radius) const;
  [[nodiscard]] const double* row(std::uint32_t i) const { return features_.row(i); }

  const FeatureMatrix& features_;
  std::size_t dims_;
  double p_;  // Minkowski p = 2, read at run time so pow() is the same libm call as sklearn's
  std::vector<std::uint32_t> index_;
  std::vector<Node> nodes_;
  std::vector<double> lower_;  // nodes x dims
  std::vector<double> upper_;
};

}  // namespace usvt::cluster::detail
