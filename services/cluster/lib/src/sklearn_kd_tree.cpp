#include "sklearn_kd_tree.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace usvt::cluster::detail {
namespace {
// Kept out of reach of constant folding: sklearn calls pow(x, p) with p = 2 held in a variable.
volatile double g_minkowski_p = 2.0;
}  // namespace

SklearnKdTree::SklearnKdTree(const FeatureMatrix& features)
    : features_(features), dims_(features.dims), p_(g_minkowski_p) {
  const std::size_t n = features.rows();
  // n_levels = int(log2(max(1, (n - 1) / leaf_size)) + 1); n_nodes = 2^n_levels - 1
  const double ratio = static_cast<double>(n - 1) / static_cast<double>(kLeafSize);
  const int levels = static_cast<int>(std::log2(std::fmax(1.0, ratio)) + 1.0);
  const std::size_t node_count = (std::size_t{1} << static_cast<unsigned>(levels)) - 1;
  nodes_.resize(node_count);
  lower_.assign(node_count * dims_, 0.0);
  upper_.assign(node_count * dims_, 0.0);
  index_.resize(n);
  std::iota(index_.begin(), index_.end(), 0U);
  build(0, 0, n);
}

void SklearnKdTree::build(std::size_t node, std::size_t begin, std::size_t end) {
  double* lo = &lower_[node * dims_];
  double* hi = &upper_[node * dims_];
  for (std::size_t k = 0; k < dims_; ++k) {
    lo[k] = std::numeric_limits<double>::infinity();
    hi[k] = -std::numeric_limits<double>::infinity();
  }
  for (std::size_t i = begin; i < end; ++i) {
    const double* r = row(index_[i]);
    for (std::size_t k = 0; k < dims_; ++k) {
      lo[k] = std::fmin(lo[k], r[k]);
      hi[k] = std::fmax(hi[k], r[k]);
    }
  }
  nodes_[node].begin = static_cast<std::uint32_t>(begin);
  nodes_[node].end = static_cast<std::uint32_t>(end);
  if (2 * node + 1 >= nodes_.size() || end - begin < 2) {
    nodes_[node].leaf = true;
    return;
  }
  nodes_[node].leaf = false;
  // Split on the dimension of largest spread (first one on ties), at the median by (value, index).
  std::size_t split_dim = 0;
  double max_spread = 0.0;
  for (std::size_t k = 0; k < dims_; ++k) {
    const double spread = hi[k] - lo[k];
    if (spread > max_spread) {
      max_spread = spread;
      split_dim = k;
    }
  }
  const std::size_t mid = (end - begin) / 2;
  const FeatureMatrix& f = features_;
  std::nth_element(index_.begin() + static_cast<std::ptrdiff_t>(begin),
                   index_.begin() + static_cast<std::ptrdiff_t>(begin + mid),
                   index_.begin() + static_cast<std::ptrdiff_t>(end),
                   [&f, split_dim](std::uint32_t a, std::uint32_t b) {
                     const double va = f.row(a)[split_dim];
                     const double vb = f.row(b)[split_dim];
                     return va == vb ? a < b : va < vb;
                   });
  build(2 * node + 1, begin, begin + mid);
  build(2 * node + 2, begin + mid, end);
}

SklearnKdTree::Verdict SklearnKdTree::classify(std::size_t node, const double* query, double radius) const {
  const double* lo = &lower_[node * dims_];
  const double* hi = &upper_[node * dims_];
  double min_dist = 0.0;
  double max_dist = 0.0;
  for (std::size_t k = 0; k < dims_; ++k) {
    const double d_lo = lo[k] - query[k];
    const double d_hi = query[k] - hi[k];
    const double d = (d_lo + std::fabs(d_lo)) + (d_hi + std::fabs(d_hi));
    min_dist += std::pow(0.5 * d, p_);
    max_dist += std::pow(std::fmax(std::fabs(d_lo), std::fabs(d_hi)), p_);
  }
  min_dist = std::pow(min_dist, 1.0 / p_);
  max_dist = std::pow(max_dist, 1.0 / p_);
  if (min_dist > radius) return Verdict::kOutside;
  if (max_dist <= radius) return Verdict::kInside;
  return nodes_[node].leaf ? Verdict::kScanLeaf : Verdict::kDescend;
}

void SklearnKdTree::radius_query(const double* query, double radius, std::vector<std::uint32_t>& out) const {
  const double reduced = radius * radius;
  std::size_t stack[64];
  std::size_t depth = 0;
  stack[depth++] = 0;
  while (depth > 0) {
    const std::size_t node = stack[--depth];
    const Node& info = nodes_[node];
    switch (classify(node, query, radius)) {
      case Verdict::kOutside:
        break;
      case Verdict::kInside:
        out.insert(out.end(), index_.begin() + info.begin, index_.begin() + info.end);
        break;
      case Verdict::kScanLeaf:
        for (std::uint32_t i = info.begin; i < info.end; ++i) {
          const double* r = row(index_[i]);
          double sum = 0.0;
          for (std::size_t k = 0; k < dims_; ++k) {
            const double d = query[k] - r[k];
            sum += d * d;
          }
          if (sum <= reduced) out.push_back(index_[i]);
        }
        break;
      case Verdict::kDescend:
        stack[depth++] = 2 * node + 2;
        stack[depth++] = 2 * node + 1;
        break;
    }
  }
}

std::size_t SklearnKdTree::count_within(const double* query, double radius, std::size_t enough) const {
  const double reduced = radius * radius;
  std::size_t count = 0;
  std::size_t stack[64];
  std::size_t depth = 0;
  stack[depth++] = 0;
  while (depth > 0 && count < enough) {
    const std::size_t node = stack[--depth];
    const Node& info = nodes_[node];
    switch (classify(node, query, radius)) {
      case Verdict::kOutside:
        break;
      case Verdict::kInside:
        count += info.end - info.begin;
        break;
      case Verdict::kScanLeaf:
        for (std::uint32_t i = info.begin; i < info.end; ++i) {
          const double* r = row(index_[i]);
          double sum = 0.0;
          for (std::size_t k = 0; k < dims_; ++k) {
            const double d = query[k] - r[k];
            sum += d * d;
          }
          if (sum <= reduced) ++count;
        }
        break;
      case Verdict::kDescend:
        stack[depth++] = 2 * node + 2;
        stack[depth++] = 2 * node + 1;
        break;
    }
  }
  return count;
}

}  // namespace usvt::cluster::detail
