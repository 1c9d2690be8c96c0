#pragma once
// Shared private core of the trackers: assignment with a cost limit solved per connected component, candidate
// pairs of overlapping boxes, class votes, the frame preamble (clock step, radar evidence, detections split
// by score), and the snapshot byte stream.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "usvt/common/status.hpp"
#include "usvt/geometry/assignment.hpp"
#include "usvt/geometry/iou.hpp"
#include "usvt/track/fusion.hpp"
#include "usvt/track/rcm.hpp"
#include "usvt/track/tracker.hpp"

namespace usvt::track::detail {

struct CostEntry {
  int row = 0;
  int col = 0;
  double cost = 0.0;
};

struct MatchResult {
  std::vector<std::pair<int, int>> matches;  // (row, col), sorted by row
  std::vector<int> unmatched_rows;           // ascending
  std::vector<int> unmatched_cols;           // ascending
};

// The result of lap.lapjv(cost, extend_cost=True, cost_limit=limit) for a matrix whose absent entries cost
// more than `limit`: the (n+m)x(n+m) extended problem (dummies at limit/2, dummy-dummy 0) solved with the
// scipy-exact solver, separately for each connected component of the entries (the optimum decomposes over
// them).
class LimitedAssignment {
 public:
  MatchResult solve(int rows, int cols, const std::vector<CostEntry>& entries, double limit);

 private:
  geometry::LinearSumAssignmentSolver solver_;
  std::vector<int> parent_;
  std::vector<double> dense_;
};

// Pairs (i, j) whose boxes overlap in x and y by more than -pad (pad 1 for the pixel-inclusive convention).
std::vector<std::pair<int, int>> overlapping_pairs(const std::vector<geometry::BoxTlbr>& a,
                                                   const std::vector<geometry::BoxTlbr>& b, double pad);

// Score-weighted class vote of a track.
class ClassVotes {
 public:
  void add(int class_id, double weight);
  [[nodiscard]] int best() const;
  [[nodiscard]] const std::vector<std::pair<int, double>>& entries() const { return votes_; }
  void set(std::vector<std::pair<int, double>> votes) { votes_ = std::move(votes); }

 private:
  std::vector<std::pair<int, double>> votes_;
};

class ByteWriter {
 public:
  template <typename T>
  void put(const T& value) {
    static_assert(std::is_trivially_copyable<T>::value, "trivially copyable only");
    const auto* p = reinterpret_cast<const std::uint8_t*>(&value);
    bytes_.insert(bytes_.end(), p, p + sizeof(T));
  }
  template <typename Derived>
  void put_matrix(const Eigen::MatrixBase<Derived>& m) {
    for (Eigen::Index i = 0; i < m.rows(); ++i)
      for (Eigen::Index j = 0; j < m.cols(); ++j)
        put<double>(m(i, j));
  }
  std::vector<std::uint8_t> take() { return std::move(bytes_); }
  std::vector<std::uint8_t>& bytes() { return bytes_; }

 private:
  std::vector<std::uint8_t> bytes_;
};

class ByteReader {
 public:
  explicit ByteReader(const std::vector<std::uint8_t>& bytes) : bytes_(bytes) {}
  template <typename T>
  bool get(T& value) {
    static_assert(std::is_trivially_copyable<T>::value, "trivially copyable only");
    if (pos_ + sizeof(T) > bytes_.size()) return fail();
    std::memcpy(&value, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return true;
  }
  template <typename Derived>
  bool get_matrix(Eigen::MatrixBase<Derived>& m) {
    for (Eigen::Index i = 0; i < m.rows(); ++i)
      for (Eigen::Index j = 0; j < m.cols(); ++j) {
        double v = 0.0;
        if (!get(v)) return false;
        m(i, j) = v;
      }
    return true;
  }
  // A count that must fit in the remaining bytes at `min_item_bytes` each.
  bool get_count(std::uint32_t& count, std::size_t min_item_bytes) {
    if (!get(count)) return false;
    if (min_item_bytes > 0 && static_cast<std::size_t>(count) * min_item_bytes > bytes_.size() - pos_)
      return fail();
    return true;
  }
  bool skip(std::size_t n) {
    if (n > bytes_.size() - pos_) return fail();
    pos_ += n;
    return true;
  }
  [[nodiscard]] bool ok() const { return ok_; }
  [[nodiscard]] bool at_end() const { return pos_ == bytes_.size(); }
  [[nodiscard]] std::size_t position() const { return pos_; }

 private:
  bool fail() {
    ok_ = false;
    return false;
  }
  const std::vector<std::uint8_t>& bytes_;
  std::size_t pos_ = 0;
  bool ok_ = true;
};

// The tracker's clock in nominal frames. Time base frames: the frame index (one step per update() when it
// does not increase). Time base seconds: anchored at the first frame index, then advanced by the sensor
// stamps at `rate_hz` (at least one step per update(); the fraction carried over); without stamps, by frame
// indices.
class FrameClock {
 public:
  FrameClock(bool seconds, double rate_hz) : seconds_(seconds), rate_hz_(rate_hz) {}
  // The new clock value after `previous`; `out_of_order` set when neither stamp nor index increased.
  std::uint32_t advance(std::uint32_t previous, std::uint32_t frame, std::int64_t stamp_ns,
                        bool& out_of_order) {
    out_of_order = false;
    if (seconds_ && stamp_ns > 0 && has_stamp_) {
      const std::int64_t last = last_stamp_ns_;
      last_stamp_ns_ = std::max(last, stamp_ns);
      if (stamp_ns > last) {
        const double exact = carry_ + static_cast<double>(stamp_ns - last) * 1e-9 * rate_hz_;
        const double step = std::max(1.0, std::round(exact));
        carry_ = std::clamp(exact - step, -0.5, 0.5);
        const double next = static_cast<double>(previous) + step;
        return next >= 4.0e9 ? previous + 1 : static_cast<std::uint32_t>(next);
      }
      out_of_order = true;
      return previous + 1;
    }
    if (seconds_ && stamp_ns > 0) {
      has_stamp_ = true;
      last_stamp_ns_ = stamp_ns;
    }
    if (frame > previous) return frame;
    out_of_order = true;
    return previous + 1;
  }

 private:
  bool seconds_;
  double rate_hz_;
  bool has_stamp_ = false;
  std::int64_t last_stamp_ns_ = 0;
  double carry_ = 0.0;
};

// The start of every update(): counts the frame (and an out-of-order one) and advances `frame` on the clock;
// returns the value before.
std::uint32_t begin_frame(FrameClock& clock, std::uint32_t& frame, const FrameInput& input,
                          TrackerStats& stats);

// The radar side of one frame: the evidence (cluster) of each input detection, and the frame's clusters while
// update() runs.
class FrameRadar {
 public:
  // `use`: the tracker uses radar in its mode; without a scan in this frame there is no evidence either.
  // `radar_yaw_in_body_deg`, when given, makes the frame's world geometry (fusion's world-frame state).
  void begin(const FrameInput& input, bool use, const RcmConfig& rcm,
             std::optional<double> radar_yaw_in_body_deg = std::nullopt);
  // Where this frame's radar positions are filtered (the radar frame unless begin() made it from the pose).
  [[nodiscard]] const FrameGeometry& geometry() const { return geometry_; }
  // The clusters are the caller's: forgotten when update() returns.
  void end() { clusters_ = nullptr; }
  [[nodiscard]] bool active() const { return clusters_ != nullptr; }
  // The evidence of input detection `input_index`; nullptr when it has none (or radar is not used).
  [[nodiscard]] const RadarEvidence* evidence_of(int input_index) const {
    if (evidence_.empty() || input_index < 0) return nullptr;
    const RadarEvidence& ev = evidence_[static_cast<std::size_t>(input_index)];
    return ev.valid ? &ev : nullptr;
  }
  [[nodiscard]] const RadarCluster* cluster_of(const RadarEvidence* ev) const {
    if (ev == nullptr || clusters_ == nullptr || ev->cluster_index < 0 ||
        static_cast<std::size_t>(ev->cluster_index) >= clusters_->size())
      return nullptr;
    return &(*clusters_)[static_cast<std::size_t>(ev->cluster_index)];
  }
  // Fusion: per cluster, whether it explains an input detection above `low_thresh` that is not free (already
  // matched); such clusters are not for coasting. `free_det` is by input index.
  [[nodiscard]] std::vector<char> taken_clusters(const FrameInput& input, const std::vector<char>& free_det,
                                                 double low_thresh) const;
  // Per cluster, whether it explains an input detection above `low_thresh` that is free (left over).
  [[nodiscard]] std::vector<char> free_detection_clusters(const FrameInput& input,
                                                          const std::vector<char>& free_det,
                                                          double low_thresh) const;
  // Per cluster, whether it explains two or more input detections above `low_thresh` (adjacent hulls the
  // radar merged into one cluster).
  [[nodiscard]] std::vector<char> shared_clusters(const FrameInput& input, double low_thresh) const;

 private:
  std::vector<RadarEvidence> evidence_;                  // per input detection, this frame
  const std::vector<RadarCluster>* clusters_ = nullptr;  // this frame's, during update()
  FrameGeometry geometry_;
};

// 1 for a detection with a non-finite field or a non-positive size (dropped: the references would divide by
// zero on it), else 0.
std::uint64_t count_invalid(const Detection& det);

// The detections a tracker takes from a frame, as indices into FrameInput::detections in input order: the
// valid ones (see count_invalid; the others are counted in `invalid`) of the sub-tracker's class
// (`class_filter`, kAllClasses: every class), split by score as the references do: score > high for the
// first association, low < score < high for the second (a score equal to high goes to neither).
struct ScoreSplit {
  std::vector<int> high;
  std::vector<int> low;
};
ScoreSplit split_by_score(const std::vector<Detection>& detections, int class_filter, double high, double low,
                          std::uint64_t& invalid);

// Erases the elements whose flag is set (by position), keeping the order of the others.
template <typename T>
void erase_flagged(std::vector<T>& items, const std::vector<char>& drop) {
  std::size_t kept = 0;
  for (std::size_t k = 0; k < items.size(); ++k) {
    if (drop[k] != 0) continue;
    if (kept != k) items[kept] = std::move(items[k]);
    ++kept;
  }
  items.erase(items.begin() + static_cast<std::ptrdiff_t>(kept), items.end());
}

// The elements of `items` at `indices`, in that order.
template <typename T>
std::vector<T> pick(const std::vector<T>& items, const std::vector<int>& indices) {
  std::vector<T> out;
  out.reserve(indices.size());
  for (int k : indices)
    out.push_back(items[static_cast<std::size_t>(k)]);
  return out;
}

// Lifetime in clock steps: frames as given, or seconds at the nominal rate.
inline int lifetime_steps(bool seconds, int frames, double lifetime_s, double rate_hz) {
  if (!seconds) return frames;
  const double steps = std::round(lifetime_s * rate_hz);
  return steps > 1.0e9 ? 1000000000 : static_cast<int>(steps);
}

// Snapshot header: magic, format version, tracker kind.
inline constexpr std::uint32_t kSnapshotMagic = 0x4b525455;  // "UTRK"
// 2: TrackerStats grew (capped_frames, dropped_class_detections); 3: fusion counters and radar anchors.
// 4: world-frame filter in the radar anchor; 5: the anchor's cluster height; 6: its last shared cluster.
inline constexpr std::uint32_t kSnapshotVersion = 6;

void write_votes(ByteWriter& w, const ClassVotes& votes);
void write_anchor(ByteWriter& w, const RadarAnchor& anchor);
bool read_anchor(ByteReader& r, RadarAnchor& anchor);
bool read_votes(ByteReader& r, ClassVotes& votes);

Status snapshot_error(const std::string& what);

}  // namespace usvt::track::detail
