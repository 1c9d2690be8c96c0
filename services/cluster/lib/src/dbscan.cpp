#include "usvt/cluster/dbscan.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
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
constexpr std::uint32_t kUnset = std::numeric_limits<std::uint32_t>::max();

// Squared Euclidean distance summed in feature order, as sklearn's euclidean_rdist.
inline double squared_distance(const double* a, const double* b, std::size_t dims) {
  double sum = 0.0;
  for (std::size_t k = 0; k < dims; ++k) {
    const double d = a[k] - b[k];
    sum += d * d;
  }
  return sum;
}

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
  std::uint32_t begin;  // range in the cell-sorted point order
  std::uint32_t end;
};

unsigned bit_width(std::uint64_t v) {
  unsigned bits = 0;
  while (v != 0) {
    ++bits;
    v >>= 1U;
  }
  return bits;
}

// Stable LSD radix sort of (key, index) pairs on the low `key_bits` bits, 11 bits per pass.
void radix_sort(std::vector<std::uint64_t>& keys, std::vector<std::uint32_t>& index, unsigned key_bits) {
  constexpr unsigned kDigitBits = 11;
  constexpr std::size_t kBuckets = std::size_t{1} << kDigitBits;
  std::vector<std::uint64_t> keys_tmp(keys.size());
  std::vector<std::uint32_t> index_tmp(index.size());
  std::vector<std::size_t> count(kBuckets);
  for (unsigned shift = 0; shift < key_bits; shift += kDigitBits) {
    std::fill(count.begin(), count.end(), 0);
    for (const std::uint64_t k : keys)
      ++count[(k >> shift) & (kBuckets - 1)];
    std::size_t total = 0;
    for (std::size_t& c : count) {
      const std::size_t here = c;
      c = total;
      total += here;
    }
    for (std::size_t i = 0; i < keys.size(); ++i) {
      const std::size_t dst = count[(keys[i] >> shift) & (kBuckets - 1)]++;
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
  const std::size_t grid_dims = std::min<std::size_t>(dims, 3);
  // A cell slightly larger than eps keeps every pair within eps in adjacent cells despite rounding in x /
  // cell.
  const double cell_size = params.eps * (1.0 + 1e-9);

  std::int64_t lo[3] = {0, 0, 0};  // unused axes stay at cell 1
  std::int64_t hi[3] = {1, 1, 1};
  std::vector<std::int64_t> coords(n * 3, 1);
  for (std::size_t k = 0; k < grid_dims; ++k) {
    double min_v = f.row(0)[k];
    double max_v = min_v;
    for (std::size_t i = 1; i < n; ++i) {
      min_v = std::min(min_v, f.row(i)[k]);
      max_v = std::max(max_v, f.row(i)[k]);
    }
    const double span_cells = (max_v - min_v) / cell_size;
    if (!(span_cells < static_cast<double>(kMaxCellsPerAxis)) ||
        std::fabs(min_v) / cell_size > static_cast<double>(kMaxCellsPerAxis) * 64.0) {
      return false;
    }
    lo[k] = static_cast<std::int64_t>(std::floor(min_v / cell_size));
    for (std::size_t i = 0; i < n; ++i) {
      coords[i * 3 + k] = static_cast<std::int64_t>(std::floor(f.row(i)[k] / cell_size)) - lo[k] + 1;
      hi[k] = std::max(hi[k], coords[i * 3 + k]);
    }
    if (hi[k] + 2 >= kMaxCellsPerAxis) return false;
  }

  // Key = cx | cy | cz with just enough bits per axis for the cell coordinates and their +1 neighbours.
  const unsigned z_bits = bit_width(static_cast<std::uint64_t>(hi[2] + 2));
  const unsigned y_bits = bit_width(static_cast<std::uint64_t>(hi[1] + 2));
  const unsigned x_bits = bit_width(static_cast<std::uint64_t>(hi[0] + 2));
  const std::uint64_t z_mask = (std::uint64_t{1} << z_bits) - 1;
  const std::uint64_t y_mask = (std::uint64_t{1} << y_bits) - 1;
  std::vector<std::uint64_t> keys(n);
  std::vector<std::uint32_t> order(n);
  for (std::size_t i = 0; i < n; ++i) {
    keys[i] = (static_cast<std::uint64_t>(coords[i * 3]) << (y_bits + z_bits)) |
              (static_cast<std::uint64_t>(coords[i * 3 + 1]) << z_bits) |
              static_cast<std::uint64_t>(coords[i * 3 + 2]);
    order[i] = static_cast<std::uint32_t>(i);
  }
  std::vector<std::int64_t>().swap(coords);
  radix_sort(keys, order, x_bits + y_bits + z_bits);
  // Features copied in cell order, and the cells as runs of equal keys.
  std::vector<double> sorted(n * dims);
  std::vector<Cell> cells;
  for (std::size_t s = 0; s < n; ++s) {
    std::copy(f.row(order[s]), f.row(order[s]) + dims,
              sorted.begin() + static_cast<std::ptrdiff_t>(s * dims));
    if (cells.empty() || cells.back().key != keys[s]) {
      cells.push_back({keys[s], static_cast<std::uint32_t>(s), static_cast<std::uint32_t>(s)});
    }
    cells.back().end = static_cast<std::uint32_t>(s + 1);
  }
  std::vector<std::uint64_t>().swap(keys);

  // Columns: runs of cells sharing (cx, cy), found through an open-addressing hash of the column key.
  struct Column {
    std::uint64_t key;  // cx | cy
    std::uint32_t first_cell;
    std::uint32_t end_cell;
  };
  std::vector<Column> columns;
  for (std::size_t c = 0; c < cells.size(); ++c) {
    const std::uint64_t column_key = cells[c].key >> z_bits;
    if (columns.empty() || columns.back().key != column_key) {
      columns.push_back({column_key, static_cast<std::uint32_t>(c), static_cast<std::uint32_t>(c)});
    }
    columns.back().end_cell = static_cast<std::uint32_t>(c + 1);
  }
  std::size_t table_size = 16;
  while (table_size < 2 * columns.size())
    table_size *= 2;
  const std::size_t table_mask = table_size - 1;
  std::vector<std::uint32_t> table(table_size, kUnset);
  auto slot_of = [table_mask](std::uint64_t key) {
    return static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ULL) >> 20U) & table_mask;
  };
  for (std::size_t c = 0; c < columns.size(); ++c) {
    std::size_t slot = slot_of(columns[c].key);
    while (table[slot] != kUnset)
      slot = (slot + 1) & table_mask;
    table[slot] = static_cast<std::uint32_t>(c);
  }
  auto find_column = [&](std::uint64_t key) -> const Column* {
    for (std::size_t slot = slot_of(key);; slot = (slot + 1) & table_mask) {
      if (table[slot] == kUnset) return nullptr;
      if (columns[table[slot]].key == key) return &columns[table[slot]];
    }
  };
  auto column_ranges = [&](const Cell& cell, std::pair<std::uint32_t, std::uint32_t>* ranges) {
    const std::uint64_t cx = cell.key >> (y_bits + z_bits);
    const std::uint64_t cy = (cell.key >> z_bits) & y_mask;
    const std::uint64_t cz = cell.key & z_mask;
    int count = 0;
    for (std::uint64_t nx = cx - 1; nx <= cx + 1; ++nx) {
      for (std::uint64_t ny = cy - 1; ny <= cy + 1; ++ny) {
        const Column* column = find_column((nx << y_bits) | ny);
        if (column == nullptr) continue;
        // z cells cz-1..cz+1 of this column are contiguous in key order
        const std::uint64_t base = column->key << z_bits;
        const auto first = cells.begin() + column->first_cell;
        const auto last = cells.begin() + column->end_cell;
        const auto a = std::lower_bound(first, last, base | (cz - 1),
                                        [](const Cell& c, std::uint64_t k) { return c.key < k; });
        const auto b = std::upper_bound(a, last, base | (cz + 1),
                                        [](std::uint64_t k, const Cell& c) { return k < c.key; });
        if (a != b) ranges[count++] = {a->begin, std::prev(b)->end};
      }
    }
    return count;
  };

  const double radius_sq = params.eps * params.eps;
  double border_lo = radius_sq;
  double border_hi = radius_sq;
  for (int u = 0; u < kBorderlineUlps; ++u) {
    border_lo = std::nextafter(border_lo, 0.0);
    border_hi = std::nextafter(border_hi, std::numeric_limits<double>::infinity());
  }

  // Pass 1: neighbourhood sizes (and the borderline check on every pair within reach).
  std::vector<std::uint8_t> core_sorted(n, 0);
  // Neighbour ranges are looked up once per cell and kept for the later passes when that stays small
  // (at most kCachedCells cells, 72 bytes each at worst); beyond that each pass looks them up again.
  constexpr std::size_t kCachedCells = std::size_t{1} << 18U;
  const bool cache_ranges = cells.size() <= kCachedCells;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> cached;
  std::vector<std::uint32_t> cached_begin;
  if (cache_ranges) {
    cached.reserve(cells.size() * 4);
    cached_begin.reserve(cells.size() + 1);
  }
  std::pair<std::uint32_t, std::uint32_t> local[9];
  // Returns the neighbour ranges of cells[c] and their count.
  auto ranges_of = [&](std::size_t c,
                       bool first_pass) -> std::pair<const std::pair<std::uint32_t, std::uint32_t>*, int> {
    if (cache_ranges && !first_pass) {
      return {cached.data() + cached_begin[c], static_cast<int>(cached_begin[c + 1] - cached_begin[c])};
    }
    const int count = column_ranges(cells[c], local);
    if (cache_ranges) {
      cached_begin.push_back(static_cast<std::uint32_t>(cached.size()));
      cached.insert(cached.end(), local, local + count);
      if (c + 1 == cells.size()) cached_begin.push_back(static_cast<std::uint32_t>(cached.size()));
    }
    return {local, count};
  };

  for (std::size_t c = 0; c < cells.size(); ++c) {
    const Cell& cell = cells[c];
    const auto [ranges, range_count] = ranges_of(c, true);
    for (std::uint32_t s = cell.begin; s < cell.end; ++s) {
      const double* ps = &sorted[s * dims];
      std::size_t count = 0;
      bool borderline = false;
      for (int r = 0; r < range_count; ++r) {
        for (std::uint32_t t = ranges[r].first; t < ranges[r].second; ++t) {
          const double d2 = squared_distance(ps, &sorted[t * dims], dims);
          // branch-free: the outcome is close to random across candidates
          count += static_cast<std::size_t>(d2 <= border_hi);
          borderline |= (d2 >= border_lo) & (d2 <= border_hi);
        }
      }
      if (borderline) return false;
      core_sorted[s] = count >= params.min_samples ? 1 : 0;
    }
  }

  // Pass 2: connected components of core points.
  UnionFind components(n);
  for (std::size_t c = 0; c < cells.size(); ++c) {
    const Cell& cell = cells[c];
    const auto [ranges, range_count] = ranges_of(c, false);
    for (std::uint32_t s = cell.begin; s < cell.end; ++s) {
      if (core_sorted[s] == 0) continue;
      const double* ps = &sorted[s * dims];
      for (int r = 0; r < range_count; ++r) {
        for (std::uint32_t t = std::max(ranges[r].first, s + 1); t < ranges[r].second; ++t) {
          if (core_sorted[t] != 0 && squared_distance(ps, &sorted[t * dims], dims) <= radius_sq) {
            components.unite(s, t);
          }
        }
      }
    }
  }

  // Number clusters by their lowest-index core point.
  std::vector<std::uint32_t> position(n);
  for (std::uint32_t s = 0; s < n; ++s)
    position[order[s]] = s;
  std::vector<int> root_label(n, -1);
  std::vector<int> label_sorted(n, -1);
  int next_label = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t s = position[i];
    if (core_sorted[s] == 0) continue;
    const std::uint32_t root = components.find(s);
    if (root_label[root] == -1) root_label[root] = next_label++;
    label_sorted[s] = root_label[root];
  }
  std::vector<int>().swap(root_label);

  // Pass 3: a non-core point joins the lowest-numbered cluster with a core point within eps.
  for (std::size_t c = 0; c < cells.size(); ++c) {
    const Cell& cell = cells[c];
    const auto [ranges, range_count] = ranges_of(c, false);
    for (std::uint32_t s = cell.begin; s < cell.end; ++s) {
      if (core_sorted[s] != 0) continue;
      const double* ps = &sorted[s * dims];
      int best = std::numeric_limits<int>::max();
      for (int r = 0; r < range_count; ++r) {
        for (std::uint32_t t = ranges[r].first; t < ranges[r].second; ++t) {
          if (core_sorted[t] != 0 && label_sorted[t] < best &&
              squared_distance(ps, &sorted[t * dims], dims) <= radius_sq) {
            best = label_sorted[t];
          }
        }
      }
      if (best != std::numeric_limits<int>::max()) label_sorted[s] = best;
    }
  }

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
