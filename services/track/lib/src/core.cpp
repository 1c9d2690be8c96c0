#include "core.hpp"

#include <algorithm>
#include <numeric>

#include "trackers.hpp"

namespace usvt::track::detail {
namespace {

int find_root(std::vector<int>& parent, int x) {
  while (parent[static_cast<std::size_t>(x)] != x) {
    parent[static_cast<std::size_t>(x)] =
        parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(x)])];
    x = parent[static_cast<std::size_t>(x)];
  }
  return x;
}

}  // namespace

MatchResult LimitedAssignment::solve(int rows, int cols, const std::vector<CostEntry>& entries,
                                     double limit) {
  MatchResult result;
  const int nodes = rows + cols;
  parent_.resize(static_cast<std::size_t>(nodes));
  std::iota(parent_.begin(), parent_.end(), 0);
  std::vector<char> has_edge(static_cast<std::size_t>(nodes), 0);
  for (const CostEntry& e : entries) {
    if (!(e.cost <= limit)) continue;  // never matched: costs more than both dummies
    const int a = find_root(parent_, e.row);
    const int b = find_root(parent_, rows + e.col);
    if (a != b) parent_[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
    has_edge[static_cast<std::size_t>(e.row)] = 1;
    has_edge[static_cast<std::size_t>(rows + e.col)] = 1;
  }
  // Group nodes by component root, in ascending node order.
  std::vector<int> root_of(static_cast<std::size_t>(nodes));
  for (int n = 0; n < nodes; ++n)
    root_of[static_cast<std::size_t>(n)] = find_root(parent_, n);
  std::vector<std::vector<int>> comp_rows, comp_cols;
  std::vector<int> comp_index(static_cast<std::size_t>(nodes), -1);
  std::vector<int> col_for_row(static_cast<std::size_t>(rows), -1);
  for (int n = 0; n < nodes; ++n) {
    if (!has_edge[static_cast<std::size_t>(n)]) continue;
    const int root = root_of[static_cast<std::size_t>(n)];
    int& ci = comp_index[static_cast<std::size_t>(root)];
    if (ci < 0) {
      ci = static_cast<int>(comp_rows.size());
      comp_rows.emplace_back();
      comp_cols.emplace_back();
    }
    if (n < rows) {
      comp_rows[static_cast<std::size_t>(ci)].push_back(n);
    } else {
      comp_cols[static_cast<std::size_t>(ci)].push_back(n - rows);
    }
  }
  // Local position of each node inside its component.
  std::vector<int> local(static_cast<std::size_t>(nodes), -1);
  for (std::size_t c = 0; c < comp_rows.size(); ++c) {
    for (std::size_t k = 0; k < comp_rows[c].size(); ++k)
      local[static_cast<std::size_t>(comp_rows[c][k])] = static_cast<int>(k);
    for (std::size_t k = 0; k < comp_cols[c].size(); ++k)
      local[static_cast<std::size_t>(rows + comp_cols[c][k])] = static_cast<int>(k);
  }
  std::vector<std::vector<const CostEntry*>> comp_entries(comp_rows.size());
  for (const CostEntry& e : entries) {
    if (!(e.cost <= limit)) continue;
    comp_entries[static_cast<std::size_t>(
                     comp_index[static_cast<std::size_t>(root_of[static_cast<std::size_t>(e.row)])])]
        .push_back(&e);
  }
  geometry::Assignment assignment;
  for (std::size_t c = 0; c < comp_rows.size(); ++c) {
    const int nr = static_cast<int>(comp_rows[c].size());
    const int nc = static_cast<int>(comp_cols[c].size());
    const int n = nr + nc;
    dense_.assign(static_cast<std::size_t>(n) * static_cast<std::size_t>(n), limit / 2.0);
    for (int i = nr; i < n; ++i)
      for (int j = nc; j < n; ++j)
        dense_[static_cast<std::size_t>(i * n + j)] = 0.0;
    const double absent = limit + 1.0;
    for (int i = 0; i < nr; ++i)
      for (int j = 0; j < nc; ++j)
        dense_[static_cast<std::size_t>(i * n + j)] = absent;
    for (const CostEntry* e : comp_entries[c]) {
      const int i = local[static_cast<std::size_t>(e->row)];
      const int j = local[static_cast<std::size_t>(rows + e->col)];
      dense_[static_cast<std::size_t>(i * n + j)] = e->cost;
    }
    if (!solver_.solve(dense_.data(), n, n, false, assignment).is_ok()) continue;
    for (std::size_t k = 0; k < assignment.row_indices.size(); ++k) {
      const int i = assignment.row_indices[k];
      const int j = assignment.col_indices[k];
      if (i < nr && j < nc && dense_[static_cast<std::size_t>(i * n + j)] <= limit) {
        col_for_row[static_cast<std::size_t>(comp_rows[c][static_cast<std::size_t>(i)])] =
            comp_cols[c][static_cast<std::size_t>(j)];
      }
    }
  }
  std::vector<char> col_used(static_cast<std::size_t>(cols), 0);
  for (int r = 0; r < rows; ++r) {
    const int col = col_for_row[static_cast<std::size_t>(r)];
    if (col >= 0) {
      result.matches.emplace_back(r, col);
      col_used[static_cast<std::size_t>(col)] = 1;
    } else {
      result.unmatched_rows.push_back(r);
    }
  }
  for (int c = 0; c < cols; ++c)
    if (!col_used[static_cast<std::size_t>(c)]) result.unmatched_cols.push_back(c);
  return result;
}

std::vector<std::pair<int, int>> overlapping_pairs(const std::vector<geometry::BoxTlbr>& a,
                                                   const std::vector<geometry::BoxTlbr>& b, double pad) {
  std::vector<std::pair<int, int>> pairs;
  if (a.empty() || b.empty()) return pairs;
  auto overlaps = [pad](const geometry::BoxTlbr& p, const geometry::BoxTlbr& q) {
    return std::min(p.x2, q.x2) - std::max(p.x1, q.x1) + pad > 0.0 &&
           std::min(p.y2, q.y2) - std::max(p.y1, q.y1) + pad > 0.0;
  };
  if (a.size() * b.size() <= 4096) {
    for (std::size_t i = 0; i < a.size(); ++i)
      for (std::size_t j = 0; j < b.size(); ++j)
        if (overlaps(a[i], b[j])) pairs.emplace_back(static_cast<int>(i), static_cast<int>(j));
    return pairs;
  }
  // Sweep over b sorted by x1: candidates for a box p have x1 < p.x2 + pad and x1 > p.x1 - max_width - pad.
  std::vector<int> order(b.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&b](int l, int r) {
    return b[static_cast<std::size_t>(l)].x1 < b[static_cast<std::size_t>(r)].x1;
  });
  std::vector<double> sorted_x1(b.size());
  double max_width = 0.0;
  for (std::size_t k = 0; k < order.size(); ++k) {
    const auto& q = b[static_cast<std::size_t>(order[k])];
    sorted_x1[k] = q.x1;
    max_width = std::max(max_width, q.x2 - q.x1);
  }
  for (std::size_t i = 0; i < a.size(); ++i) {
    const auto& p = a[i];
    const double lo = p.x1 - max_width - pad;
    auto it = std::lower_bound(sorted_x1.begin(), sorted_x1.end(), lo);
    for (auto k = static_cast<std::size_t>(it - sorted_x1.begin());
         k < sorted_x1.size() && sorted_x1[k] < p.x2 + pad; ++k) {
      const int j = order[k];
      if (overlaps(p, b[static_cast<std::size_t>(j)])) pairs.emplace_back(static_cast<int>(i), j);
    }
  }
  std::sort(pairs.begin(), pairs.end());
  return pairs;
}

std::uint32_t begin_frame(FrameClock& clock, std::uint32_t& frame, const FrameInput& input,
                          TrackerStats& stats) {
  ++stats.frames;
  bool out_of_order = false;
  const std::uint32_t previous = frame;
  frame = clock.advance(frame, input.frame, input.stamp_ns, out_of_order);
  if (out_of_order) ++stats.out_of_order_frames;
  return previous;
}

void FrameRadar::begin(const FrameInput& input, bool use, const RcmConfig& rcm,
                       std::optional<double> radar_yaw_in_body_deg) {
  evidence_.clear();
  geometry_ = radar_yaw_in_body_deg ? frame_geometry(input.ego, *radar_yaw_in_body_deg) : FrameGeometry{};
  clusters_ = use && input.radar_available ? &input.clusters : nullptr;
  if (clusters_ == nullptr) return;
  std::vector<BoxTlwh> boxes;
  boxes.reserve(input.detections.size());
  for (const auto& d : input.detections)
    boxes.push_back(d.box);
  evidence_ = associate_radar_evidence(boxes, input.clusters, rcm);
}

std::vector<char> FrameRadar::taken_clusters(const FrameInput& input, const std::vector<char>& free_det,
                                             double low_thresh) const {
  std::vector<char> taken(input.clusters.size(), 0);
  for (std::size_t k = 0; k < evidence_.size(); ++k)
    if (evidence_[k].valid && free_det[k] == 0 && input.detections[k].score > low_thresh)
      taken[static_cast<std::size_t>(evidence_[k].cluster_index)] = 1;
  return taken;
}

std::vector<char> FrameRadar::free_detection_clusters(const FrameInput& input,
                                                      const std::vector<char>& free_det,
                                                      double low_thresh) const {
  std::vector<char> matched(free_det.size(), 0);
  for (std::size_t k = 0; k < free_det.size(); ++k)
    matched[k] = free_det[k] != 0 ? 0 : 1;
  return taken_clusters(input, matched, low_thresh);
}

std::vector<char> FrameRadar::shared_clusters(const FrameInput& input, double low_thresh) const {
  std::vector<int> explained(input.clusters.size(), 0);
  for (std::size_t k = 0; k < evidence_.size(); ++k)
    if (evidence_[k].valid && input.detections[k].score > low_thresh)
      ++explained[static_cast<std::size_t>(evidence_[k].cluster_index)];
  std::vector<char> shared(explained.size(), 0);
  for (std::size_t c = 0; c < explained.size(); ++c)
    shared[c] = explained[c] >= 2 ? 1 : 0;
  return shared;
}

std::uint64_t count_invalid(const Detection& det) {
  const BoxTlwh& b = det.box;
  const bool finite = std::isfinite(b.left) && std::isfinite(b.top) && std::isfinite(b.width) &&
                      std::isfinite(b.height) && std::isfinite(det.score);
  return finite && b.width > 0.0 && b.height > 0.0 ? 0U : 1U;
}

ScoreSplit split_by_score(const std::vector<Detection>& detections, int class_filter, double high, double low,
                          std::uint64_t& invalid) {
  ScoreSplit split;
  for (std::size_t k = 0; k < detections.size(); ++k) {
    const Detection& in = detections[k];
    if (count_invalid(in) != 0U) {
      ++invalid;
      continue;
    }
    if (class_filter != kAllClasses && (in.class_id < 0 ? -1 : in.class_id) != class_filter) continue;
    if (in.score > high) {
      split.high.push_back(static_cast<int>(k));
    } else if (in.score > low && in.score < high) {
      split.low.push_back(static_cast<int>(k));
    }
  }
  return split;
}

void ClassVotes::add(int class_id, double weight) {
  for (auto& v : votes_) {
    if (v.first == class_id) {
      v.second += weight;
      return;
    }
  }
  votes_.emplace_back(class_id, weight);
}

int ClassVotes::best() const {
  int best = -1;
  double best_weight = -1.0;
  for (const auto& v : votes_) {
    if (v.second > best_weight) {
      best = v.first;
      best_weight = v.second;
    }
  }
  return best;
}

void write_anchor(ByteWriter& w, const RadarAnchor& a) {
  w.put(static_cast<std::uint8_t>(a.valid));
  w.put(a.radar_frame);
  w.put(a.camera_frame);
  for (double v : {a.range_m, a.azimuth_deg, a.x_m, a.y_m})
    w.put(v);
  w.put(static_cast<std::uint8_t>(a.offset_valid));
  for (double v : {a.offset_u_px, a.offset_v_px, a.camera_range_m, a.camera_width_px, a.camera_height_px})
    w.put(v);
  w.put(a.coast_steps);
  w.put(static_cast<std::uint8_t>(a.height_valid));
  w.put(a.height_m);
  w.put(a.shared_frame);
  w.put(static_cast<std::uint8_t>(a.world.frame));
  w.put(a.world.step);
  for (double v : a.world.x)
    w.put(v);
  for (double v : a.world.p)
    w.put(v);
  w.put(a.world.updates);
  w.put(a.world.misses);
  w.put(a.world.range_m);
}

bool read_anchor(ByteReader& r, RadarAnchor& a) {
  std::uint8_t valid = 0, offset_valid = 0;
  const bool ok = r.get(valid) && r.get(a.radar_frame) && r.get(a.camera_frame) && r.get(a.range_m) &&
                  r.get(a.azimuth_deg) && r.get(a.x_m) && r.get(a.y_m) && r.get(offset_valid) &&
                  r.get(a.offset_u_px) && r.get(a.offset_v_px) && r.get(a.camera_range_m) &&
                  r.get(a.camera_width_px) && r.get(a.camera_height_px) && r.get(a.coast_steps);
  std::uint8_t height_valid = 0;
  const bool height_ok = r.get(height_valid) && r.get(a.height_m) && r.get(a.shared_frame);
  a.height_valid = height_valid != 0;
  a.valid = valid != 0;
  a.offset_valid = offset_valid != 0;
  std::uint8_t frame = 0;
  bool world_ok = r.get(frame) && frame <= static_cast<std::uint8_t>(StateFrame::kEnu) && r.get(a.world.step);
  for (double& v : a.world.x)
    world_ok = world_ok && r.get(v);
  for (double& v : a.world.p)
    world_ok = world_ok && r.get(v);
  world_ok = world_ok && r.get(a.world.updates) && r.get(a.world.misses) && r.get(a.world.range_m);
  a.world.frame = static_cast<StateFrame>(frame);
  return ok && height_ok && world_ok;
}

void write_votes(ByteWriter& w, const ClassVotes& votes) {
  w.put<std::uint32_t>(static_cast<std::uint32_t>(votes.entries().size()));
  for (const auto& v : votes.entries()) {
    w.put<std::int32_t>(v.first);
    w.put<double>(v.second);
  }
}

bool read_votes(ByteReader& r, ClassVotes& votes) {
  std::uint32_t n = 0;
  if (!r.get_count(n, 12)) return false;
  std::vector<std::pair<int, double>> entries;
  for (std::uint32_t k = 0; k < n; ++k) {
    std::int32_t c = 0;
    double weight = 0.0;
    if (!r.get(c) || !r.get(weight)) return false;
    entries.emplace_back(c, weight);
  }
  votes.set(std::move(entries));
  return true;
}

Status snapshot_error(const std::string& what) {
  return error(StatusCode::kParseError, "tracker snapshot: " + what);
}

}  // namespace usvt::track::detail
