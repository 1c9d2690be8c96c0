#include "usvt/cluster/dbscan.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <numeric>
#include <utility>

#include "sklearn_kd_tree.hpp"

namespace usvt::cluster {
namespace {

// sklearn's NearestNeighbors (n_neighbors=5 inside DBSCAN) takes the brute-force path when 5 >= n // 2.
constexpr std::size_t kSklearnBruteMaxRows = 11;
// Pairs whose squared distance lies this many ulps around eps^2 are "borderline": there the KD-tree's
// whole-node acceptance (sqrt of a node bound) can differ from a per-pair test, so the grid hands over to the
// tree replica.
constexpr int kBorderlineUlps = 16;
// Cell coordinates must fit 21 bits per axis in the packed key.
constexpr std::int64_t kMaxCellsPerAxis = (std::int64_t{1} << 21) - 4;
// The third feature is left out of the cell key when it spans at most this many cells (a 3x3x3 neighbourhood
// would then prune almost nothing along it).
constexpr double kMinGriddedSpanCells = 3.0;
// Pairs within eps kept between the passes (8 bytes each): at most this many per point and in total; the
// cells beyond the budget are scanned again instead.
constexpr std::size_t kMaxStoredPairsPerPoint = 16;
constexpr std::size_t kMaxStoredPairs = std::size_t{1} << 22;

bool valid_input(const FeatureMatrix& features, const DbscanParams& params) {
  if (!(params.eps > 0.0) || !std::isfinite(params.eps) || params.min_samples < 1) return false;
  if (features.dims < 1 || features.dims > 4) return false;
  if (features.values.size() % features.dims != 0) return false;
  return std::all_of(features.values.begin(), features.values.end(),
                     [](double v) { return std::isfinite(v); });
}

DbscanResult noise_result(std::size_t n) {
  DbscanResult result;
  result.labels.assign(n, -1);
  result.core.assign(n, 0);
  return result;
}

// Grows clusters exactly as sklearn's dbscan_inner from per-point neighbourhood queries: seeds are the
// unlabelled core points in index order; a cluster takes every point in N(p) of each of its core points p.
template <typename Neighbours>
void expand_clusters(std::size_t n, Neighbours&& neighbours, DbscanResult& result) {
  std::vector<std::uint32_t> stack;
  std::vector<std::uint32_t> found;
  int next_label = 0;
  for (std::size_t seed = 0; seed < n; ++seed) {
    if (result.labels[seed] != -1 || result.core[seed] == 0) continue;
    const int label = next_label++;
    result.labels[seed] = label;
    stack.push_back(static_cast<std::uint32_t>(seed));
    while (!stack.empty()) {
      const std::uint32_t p = stack.back();
      stack.pop_back();
      found.clear();
      neighbours(p, found);
      for (const std::uint32_t q : found) {
        if (result.labels[q] != -1) continue;
        result.labels[q] = label;
        if (result.core[q] != 0) stack.push_back(q);
      }
    }
  }
  result.num_clusters = next_label;
}

// ---- n < 12: sklearn's EuclideanRadiusNeighbors (|x|^2 + (-2 x.y) + |y|^2, clipped at 0, against eps^2)
// ----
DbscanResult run_small_brute(const FeatureMatrix& f, const DbscanParams& params) {
  const std::size_t n = f.rows();
  const std::size_t dims = f.dims;
  DbscanResult result = noise_result(n);
  result.search = NeighbourSearch::kSmallBrute;
  std::vector<double> norms(n);
  for (std::size_t i = 0; i < n; ++i) {
    double s = 0.0;
    for (std::size_t k = 0; k < dims; ++k)
      s += f.row(i)[k] * f.row(i)[k];
    norms[i] = s;
  }
  const double radius_sq = params.eps * params.eps;
  auto is_neighbour = [&](std::size_t i, std::size_t j) {
    double dot = 0.0;
    for (std::size_t k = 0; k < dims; ++k)
      dot += f.row(j)[k] * f.row(i)[k];
    const double middle = -2.0 * dot;
    const double squared = std::max(0.0, norms[i] + middle + norms[j]);
    return squared <= radius_sq;
  };
  auto neighbours = [&](std::uint32_t i, std::vector<std::uint32_t>& out) {
    for (std::size_t j = 0; j < n; ++j) {
      if (is_neighbour(i, j)) out.push_back(static_cast<std::uint32_t>(j));
    }
  };
  std::vector<std::uint32_t> found;
  for (std::size_t i = 0; i < n; ++i) {
    found.clear();
    neighbours(static_cast<std::uint32_t>(i), found);
    result.core[i] = found.size() >= params.min_samples ? 1 : 0;
  }
  expand_clusters(n, neighbours, result);
  return result;
}

// ---- replica of sklearn's KD-tree radius query ----
DbscanResult run_kd_tree(const FeatureMatrix& f, const DbscanParams& params) {
  const std::size_t n = f.rows();
  DbscanResult result = noise_result(n);
  result.search = NeighbourSearch::kSklearnKdTree;
  const detail::SklearnKdTree tree(f);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t count = tree.count_within(f.row(i), params.eps, params.min_samples);
    result.core[i] = count >= params.min_samples ? 1 : 0;
  }
  expand_clusters(
      n,
      [&](std::uint32_t p, std::vector<std::uint32_t>& out) { tree.radius_query(f.row(p), params.eps, out); },
      result);
  return result;
}

// ---- eps-cell hash ----
class UnionFind {
 public:
  explicit UnionFind(std::size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0U); }
  std::uint32_t find(std::uint32_t x) {
    while (parent_[x] != x) {
      parent_[x] = parent_[parent_[x]];
      x = parent_[x];
    }
    return x;
  }
  void unite(std::uint32_t a, std::uint32_t b) {
    a = find(a);
    b = find(b);
    if (a == b) return;
    if (a < b) std::swap(a, b);
    parent_[a] = b;  // the lower index becomes the root
  }

 private:
  std::vector<std::uint32_t> parent_;
};

struct Cell {
  std::uint64_t key;
  std::uint32_t begin;  // first point of the cell in cell-sorted order; the next cell's begin ends it
};

// A pair of points (cell-sorted indices, first < second) at squared distance <= eps^2.
struct Pair {
  std::uint32_t first;
  std::uint32_t second;
};

struct PairSpan {
  const Pair* data;
  std::size_t size;
  [[nodiscard]] const Pair* begin() const { return data; }
  [[nodiscard]] const Pair* end() const { return data + size; }
};

// The points of the cells that follow a cell in key order among its 3x3x3 neighbours, as at most 5 ranges
// of the cell-sorted order: the cell itself with the next z cell, then the z runs (cz-1..cz+1) of the columns
// (cx, cy+1), (cx+1, cy-1), (cx+1, cy), (cx+1, cy+1). Without a z axis in the grid (all cz equal) these are
// two key runs: the cell with (cx, cy+1), and (cx+1, cy-1..cy+1). Every pair of cells within reach is visited
// once, from its lower cell. Queried for ascending cells, it finds each run by walking one cursor per run,
// since the wanted keys grow with the cell's key (no hash, no search).
class ForwardNeighbours {
 public:
  struct Ranges {
    std::uint32_t begin[5];
    std::uint32_t end[5];
    int count;
  };

  ForwardNeighbours(const std::vector<Cell>& cells, unsigned y_bits, unsigned z_bits, bool z_in_grid)
      : cells_(cells) {
    const std::uint64_t y_step = std::uint64_t{1} << z_bits;
    const std::uint64_t x_step = std::uint64_t{1} << (y_bits + z_bits);
    if (z_in_grid) {
      own_high_ = 1;
      const std::uint64_t columns[4] = {y_step, x_step - y_step, x_step, x_step + y_step};
      for (const std::uint64_t column : columns) {
        low_[runs_] = column - 1;
        high_[runs_] = column + 1;
        ++runs_;
      }
    } else {
      own_high_ = y_step;
      low_[0] = x_step - y_step;
      high_[0] = x_step + y_step;
      runs_ = 1;
    }
  }

  // `cells_` ends with a sentinel {max key, n}; c < cells_.size() - 1, ascending between calls.
  void get(std::size_t c, Ranges& ranges) {
    const std::uint64_t key = cells_[c].key;
    std::size_t own_end = c + 1;
    while (cells_[own_end].key <= key + own_high_)
      ++own_end;
    ranges.begin[0] = cells_[c].begin;
    ranges.end[0] = cells_[own_end].begin;
    int count = 1;
    for (int j = 0; j < runs_; ++j) {
      const std::uint64_t low = key + low_[j];
      const std::uint64_t high = key + high_[j];
      std::size_t first = cursor_[j];
      while (cells_[first].key < low)
        ++first;
      cursor_[j] = first;
      std::size_t last = first;
      while (cells_[last].key <= high)
        ++last;
      if (last == first) continue;
      const std::uint32_t begin = cells_[first].begin;
      if (begin == ranges.end[count - 1]) {
        ranges.end[count - 1] = cells_[last].begin;  // adjacent runs merge
      } else {
        ranges.begin[count] = begin;
        ranges.end[count] = cells_[last].begin;
        ++count;
      }
    }
    ranges.count = count;
  }

 private:
  const std::vector<Cell>& cells_;
  std::uint64_t own_high_ = 1;
  std::uint64_t low_[4] = {0, 0, 0, 0};  // key offsets of each run
  std::uint64_t high_[4] = {0, 0, 0, 0};
  std::size_t cursor_[4] = {0, 0, 0, 0};
  int runs_ = 0;
};

unsigned bit_width(std::uint64_t v) {
  unsigned bits = 0;
  while (v != 0) {
    ++bits;
    v >>= 1U;
  }
  return bits;
}

// Stable LSD radix sort of (key, index) pairs on the low `key_bits` bits, in as few passes of at most 11 bits
// as cover them (the digit counts of all passes are taken in one read).
void radix_sort(std::vector<std::uint64_t>& keys, std::vector<std::uint32_t>& index, unsigned key_bits) {
  constexpr unsigned kMaxDigitBits = 11;
  const unsigned passes = std::max(1U, (key_bits + kMaxDigitBits - 1) / kMaxDigitBits);
  const unsigned digit_bits = (key_bits + passes - 1) / passes;
  const std::size_t buckets = std::size_t{1} << digit_bits;
  const std::uint64_t mask = buckets - 1;
  std::vector<std::uint32_t> count(buckets * passes, 0);
  for (const std::uint64_t k : keys) {
    for (unsigned p = 0; p < passes; ++p)
      ++count[p * buckets + ((k >> (p * digit_bits)) & mask)];
  }
  std::vector<std::uint64_t> keys_tmp(keys.size());
  std::vector<std::uint32_t> index_tmp(index.size());
  for (unsigned p = 0; p < passes; ++p) {
    std::uint32_t* offset = &count[p * buckets];
    std::uint32_t total = 0;
    for (std::size_t b = 0; b < buckets; ++b) {
      const std::uint32_t here = offset[b];
      offset[b] = total;
      total += here;
    }
    const unsigned shift = p * digit_bits;
    for (std::size_t i = 0; i < keys.size(); ++i) {
      const std::uint32_t dst = offset[(keys[i] >> shift) & mask]++;
      keys_tmp[dst] = keys[i];
      index_tmp[dst] = index[i];
    }
    keys.swap(keys_tmp);
    index.swap(index_tmp);
  }
}

// Returns false when the input needs the tree replica (borderline pair, or coordinates too spread for the
// key).
// kDims: the feature count when known at compile time (lets the distance loops unroll), 0 = f.dims.
template <std::size_t kDims>
bool run_grid_impl(const FeatureMatrix& f, const DbscanParams& params, DbscanResult& result) {
  const std::size_t n = f.rows();
  const std::size_t dims = kDims != 0 ? kDims : f.dims;
  // A cell slightly larger than eps keeps every pair within eps in adjacent cells despite the rounding of
  // (v - min) / cell, which is relative to the span (at most 2^21 cells), far below the 1e-7 margin.
  const double cell_size = params.eps * (1.0 + 1e-7);
  const double per_cell = 1.0 / cell_size;

  // Cell coordinate per axis: (v - min) / cell truncated, plus 1 so that every cell has a -1 neighbour;
  // axes not in the grid stay at cell 1.
  double min_v[3] = {0.0, 0.0, 0.0};
  std::int64_t hi[3] = {1, 1, 1};
  std::size_t grid_dims = std::min<std::size_t>(dims, 3);
  for (std::size_t k = 0; k < grid_dims; ++k) {
    double low = f.row(0)[k];
    double high = low;
    for (std::size_t i = 1; i < n; ++i) {
      const double v = f.values[i * dims + k];
      low = std::min(low, v);
      high = std::max(high, v);
    }
    const double span_cells = (high - low) * per_cell;
    if (!(span_cells < static_cast<double>(kMaxCellsPerAxis))) return false;
    if (k == 2 && span_cells <= kMinGriddedSpanCells) {
      grid_dims = 2;
      break;
    }
    min_v[k] = low;
    hi[k] = static_cast<std::int64_t>(span_cells) + 1;
    if (hi[k] + 2 >= kMaxCellsPerAxis) return false;
  }

  // Key = cx | cy | cz with just enough bits per axis for the cell coordinates and their +1 neighbours.
  const unsigned z_bits = bit_width(static_cast<std::uint64_t>(hi[2] + 2));
  const unsigned y_bits = bit_width(static_cast<std::uint64_t>(hi[1] + 2));
  const unsigned x_bits = bit_width(static_cast<std::uint64_t>(hi[0] + 2));
  const unsigned shift[3] = {y_bits + z_bits, z_bits, 0};
  std::vector<std::uint64_t> keys(n);
  std::vector<std::uint32_t> order(n);
  for (std::size_t i = 0; i < n; ++i) {
    std::uint64_t key = 0;
    for (std::size_t k = 0; k < 3; ++k) {
      const std::uint64_t cell =
          k < grid_dims ? static_cast<std::uint64_t>((f.values[i * dims + k] - min_v[k]) * per_cell) + 1 : 1;
      key |= cell << shift[k];
    }
    keys[i] = key;
    order[i] = static_cast<std::uint32_t>(i);
  }
  radix_sort(keys, order, x_bits + y_bits + z_bits);

  // Features in cell order, one array per feature (the distance loops read them contiguously), and the cells
  // as runs of equal keys, closed by a sentinel.
  std::vector<double> sorted(n * dims);
  std::vector<Cell> cells(n + 1);
  std::size_t cell_count = 0;
  for (std::size_t s = 0; s < n; ++s) {
    const double* row = f.row(order[s]);
    for (std::size_t k = 0; k < dims; ++k)
      sorted[k * n + s] = row[k];
    if (s == 0 || keys[s] != keys[s - 1]) cells[cell_count++] = {keys[s], static_cast<std::uint32_t>(s)};
  }
  cells[cell_count] = {std::numeric_limits<std::uint64_t>::max(), static_cast<std::uint32_t>(n)};
  cells.resize(cell_count + 1);
  std::vector<std::uint64_t>().swap(keys);
  const double* feature[4] = {sorted.data(), sorted.data() + n, sorted.data() + (dims > 2 ? 2 * n : 0),
                              sorted.data() + (dims > 3 ? 3 * n : 0)};
  // Squared distance summed in feature order (as sklearn's euclidean_rdist) from a point held in `p`.
  auto squared_distance_to = [&feature, dims](const double* p, std::uint32_t t) {
    double sum = 0.0;
    for (std::size_t k = 0; k < dims; ++k) {
      const double d = p[k] - feature[k][t];
      sum += d * d;
    }
    return sum;
  };

  const double radius_sq = params.eps * params.eps;
  double border_lo = radius_sq;
  double border_hi = radius_sq;
  for (int u = 0; u < kBorderlineUlps; ++u) {
    border_lo = std::nextafter(border_lo, 0.0);
    border_hi = std::nextafter(border_hi, std::numeric_limits<double>::infinity());
  }
  if (!(border_lo > 0.0)) return false;  // the distance 0 of a point to itself would be borderline

  // One distance pass over every pair within reach: neighbourhood sizes, the borderline check, and the pairs
  // within eps, kept while they fit the budget (cells from `stored_cells` on are scanned again later).
  const std::size_t pair_budget = std::min(kMaxStoredPairsPerPoint * n, kMaxStoredPairs);
  // Not value-initialised: only the first pair_count entries are read.
  std::size_t pair_capacity = std::min(pair_budget, 4 * n + 64);
  std::unique_ptr<Pair[]> pairs(new Pair[pair_capacity]);
  std::size_t pair_count = 0;
  std::size_t stored_cells = cell_count;
  std::vector<std::uint32_t> sizes(n, 1);  // a point is in its own neighbourhood
  ForwardNeighbours::Ranges ranges{};
  {
    ForwardNeighbours forward(cells, y_bits, z_bits, grid_dims == 3);
    bool storing = true;
    for (std::size_t c = 0; c < cell_count; ++c) {
      forward.get(c, ranges);
      const std::uint32_t cell_begin = cells[c].begin;
      const std::uint32_t cell_end = cells[c + 1].begin;
      if (storing) {
        std::size_t reach = 0;
        for (int r = 0; r < ranges.count; ++r)
          reach += ranges.end[r] - ranges.begin[r];
        const std::size_t most = pair_count + (cell_end - cell_begin) * reach;
        if (most > pair_capacity) {
          if (most <= pair_budget) {
            pair_capacity = std::min(pair_budget, std::max(most, 2 * pair_capacity));
            std::unique_ptr<Pair[]> larger(new Pair[pair_capacity]);
            std::copy(pairs.get(), pairs.get() + pair_count, larger.get());
            pairs.swap(larger);
          } else {
            storing = false;
            stored_cells = c;
          }
        }
      }
      bool borderline = false;
      for (std::uint32_t s = cell_begin; s < cell_end; ++s) {
        double p[4];
        for (std::size_t k = 0; k < dims; ++k)
          p[k] = feature[k][s];
        std::uint32_t found = 0;
        for (int r = 0; r < ranges.count; ++r) {
          const std::uint32_t first = r == 0 ? s + 1 : ranges.begin[r];
          // branch-free: the outcome is close to random across candidates
          for (std::uint32_t t = first; t < ranges.end[r]; ++t) {
            const double d2 = squared_distance_to(p, t);
            const bool within = d2 <= border_hi;
            borderline |= within & (d2 >= border_lo);
            found += within;
            sizes[t] += within;
            if (storing) {
              pairs[pair_count] = {s, t};
              pair_count += within;
            }
          }
        }
        sizes[s] += found;
      }
      if (borderline) return false;
    }
  }

  const PairSpan stored{pairs.get(), pair_count};
  std::vector<std::uint8_t> core_sorted(n);
  for (std::size_t s = 0; s < n; ++s)
    core_sorted[s] = sizes[s] >= params.min_samples ? 1 : 0;
  std::vector<std::uint32_t>().swap(sizes);

  // Pairs within eps of the cells not stored, for which `wanted` (checked first) holds.
  auto rescan = [&](auto&& wanted, auto&& on_pair) {
    if (stored_cells == cell_count) return;
    ForwardNeighbours forward(cells, y_bits, z_bits, grid_dims == 3);
    for (std::size_t c = 0; c < cell_count; ++c) {
      forward.get(c, ranges);
      if (c < stored_cells) continue;
      for (std::uint32_t s = cells[c].begin; s < cells[c + 1].begin; ++s) {
        double p[4];
        for (std::size_t k = 0; k < dims; ++k)
          p[k] = feature[k][s];
        for (int r = 0; r < ranges.count; ++r) {
          for (std::uint32_t t = r == 0 ? s + 1 : ranges.begin[r]; t < ranges.end[r]; ++t) {
            if (wanted(s, t) && squared_distance_to(p, t) <= radius_sq) on_pair(s, t);
          }
        }
      }
    }
  };

  // Connected components of core points.
  UnionFind components(n);
  auto both_core = [&core_sorted](std::uint32_t s, std::uint32_t t) {
    return (core_sorted[s] & core_sorted[t]) != 0;
  };
  auto unite = [&components](std::uint32_t s, std::uint32_t t) { components.unite(s, t); };
  for (const Pair& pair : stored) {
    if (both_core(pair.first, pair.second)) unite(pair.first, pair.second);
  }
  rescan(both_core, unite);

  // Number clusters by their lowest-index core point.
  std::vector<int> label_sorted(n, -1);
  int next_label = 0;
  {
    std::vector<std::uint32_t> position(n);
    for (std::uint32_t s = 0; s < n; ++s)
      position[order[s]] = s;
    std::vector<int> root_label(n, -1);
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint32_t s = position[i];
      if (core_sorted[s] == 0) continue;
      const std::uint32_t root = components.find(s);
      if (root_label[root] == -1) root_label[root] = next_label++;
      label_sorted[s] = root_label[root];
    }
  }

  // A non-core point joins the lowest-numbered cluster with a core point within eps (-1 compares as the
  // largest unsigned value).
  auto one_core = [&core_sorted](std::uint32_t s, std::uint32_t t) {
    return core_sorted[s] != core_sorted[t];
  };
  auto join = [&core_sorted, &label_sorted](std::uint32_t s, std::uint32_t t) {
    const std::uint32_t border = core_sorted[s] != 0 ? t : s;
    const std::uint32_t core = border == s ? t : s;
    if (static_cast<unsigned>(label_sorted[core]) < static_cast<unsigned>(label_sorted[border])) {
      label_sorted[border] = label_sorted[core];
    }
  };
  for (const Pair& pair : stored) {
    if (one_core(pair.first, pair.second)) join(pair.first, pair.second);
  }
  rescan(one_core, join);

  result = noise_result(n);
  result.search = NeighbourSearch::kGrid;
  result.num_clusters = next_label;
  for (std::uint32_t s = 0; s < n; ++s) {
    result.labels[order[s]] = label_sorted[s];
    result.core[order[s]] = core_sorted[s];
  }
  return true;
}

bool run_grid(const FeatureMatrix& f, const DbscanParams& params, DbscanResult& result) {
  if (f.dims == 3) return run_grid_impl<3>(f, params, result);
  if (f.dims == 4) return run_grid_impl<4>(f, params, result);
  return run_grid_impl<0>(f, params, result);
}

}  // namespace

DbscanResult dbscan_with(const FeatureMatrix& features, const DbscanParams& params, NeighbourSearch search) {
  const std::size_t n = features.rows();
  if (n == 0 || !valid_input(features, params)) return noise_result(n);
  switch (search) {
    case NeighbourSearch::kSmallBrute:
      return run_small_brute(features, params);
    case NeighbourSearch::kSklearnKdTree:
      return run_kd_tree(features, params);
    case NeighbourSearch::kGrid: {
      DbscanResult result;
      if (run_grid(features, params, result)) return result;
      return run_kd_tree(features, params);
    }
    case NeighbourSearch::kNone:
      break;
  }
  return noise_result(n);
}

DbscanResult dbscan(const FeatureMatrix& features, const DbscanParams& params) {
  const std::size_t n = features.rows();
  if (n <= kSklearnBruteMaxRows) return dbscan_with(features, params, NeighbourSearch::kSmallBrute);
  return dbscan_with(features, params, NeighbourSearch::kGrid);
}

}  // namespace usvt::cluster
