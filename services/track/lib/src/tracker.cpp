#include "usvt/track/tracker.hpp"

#include <map>

#include "core.hpp"
#include "trackers.hpp"

namespace usvt::track {
namespace detail {
namespace {

// One sub-tracker per class; ids from one shared counter so they never collide across classes.
class PerClassTracker final : public Tracker {
 public:
  explicit PerClassTracker(const TrackerConfig& config)
      : config_(config), ids_(std::make_shared<IdCounter>()) {}

  std::vector<TrackOutput> update(const FrameInput& input) override {
    ++stats_.frames;
    // Classes seen now get a sub-tracker; every existing sub-tracker is updated every frame.
    for (const Detection& d : input.detections)
      if (!sub_for(d.class_id < 0 ? -1 : d.class_id)) ++dropped_class_detections_;
    std::vector<TrackOutput> out;
    for (auto& [cls, sub] : subs_) {
      std::vector<TrackOutput> part = sub->update(input);
      out.insert(out.end(), part.begin(), part.end());
    }
    aggregate_stats();
    return out;
  }

  [[nodiscard]] std::vector<std::uint8_t> snapshot() const override {
    ByteWriter w;
    w.put(kSnapshotMagic);
    w.put(kSnapshotVersion);
    w.put(static_cast<std::uint32_t>(config_.kind) | 0x100U);
    w.put(ids_->last);
    w.put(stats_.frames);
    w.put(static_cast<std::uint32_t>(subs_.size()));
    for (const auto& [cls, sub] : subs_) {
      std::vector<std::uint8_t> bytes = sub->snapshot();
      w.put(static_cast<std::int32_t>(cls));
      w.put(static_cast<std::uint64_t>(bytes.size()));
      w.bytes().insert(w.bytes().end(), bytes.begin(), bytes.end());
    }
    return w.take();
  }

  [[nodiscard]] Status restore(const std::vector<std::uint8_t>& bytes) override {
    ByteReader r(bytes);
    std::uint32_t magic = 0, version = 0, kind = 0, n = 0;
    std::uint64_t last = 0, frames = 0;
    if (!r.get(magic) || magic != kSnapshotMagic) return snapshot_error("not a tracker snapshot (bad magic)");
    if (!r.get(version) || version != kSnapshotVersion) return snapshot_error("unsupported version");
    if (!r.get(kind) || kind != (static_cast<std::uint32_t>(config_.kind) | 0x100U))
      return snapshot_error("not a per-class snapshot of this tracker kind");
    if (!r.get(last) || !r.get(frames) || !r.get_count(n, 12)) return snapshot_error("truncated header");
    auto ids = std::make_shared<IdCounter>();
    ids->last = last;
    std::map<int, std::unique_ptr<Tracker>> subs;
    std::size_t pos = r.position();
    for (std::uint32_t k = 0; k < n; ++k) {
      std::int32_t cls = 0;
      std::uint64_t size = 0;
      if (!r.get(cls) || !r.get(size)) return snapshot_error("truncated class entry");
      pos = r.position();
      if (size > bytes.size() - pos) return snapshot_error("truncated class snapshot");
      std::vector<std::uint8_t> part(bytes.begin() + static_cast<std::ptrdiff_t>(pos),
                                     bytes.begin() + static_cast<std::ptrdiff_t>(pos + size));
      auto sub = make_sub(cls, ids);
      USVT_RETURN_IF_ERROR(sub->restore(part));
      subs.emplace(cls, std::move(sub));
      if (!r.skip(static_cast<std::size_t>(size))) return snapshot_error("truncated class snapshot");
    }
    if (!r.at_end()) return snapshot_error("trailing bytes");
    ids->last = std::max(ids->last, last);
    ids_ = ids;
    subs_ = std::move(subs);
    stats_.frames = frames;
    aggregate_stats();
    return Status::ok();
  }

  [[nodiscard]] TrackerKind kind() const override { return config_.kind; }
  [[nodiscard]] const TrackerStats& stats() const override { return stats_; }
  [[nodiscard]] std::uint64_t last_id() const override { return ids_->last; }

 private:
  std::unique_ptr<Tracker> make_sub(int cls, std::shared_ptr<IdCounter> ids) const {
    if (config_.kind == TrackerKind::kByteTrack || config_.kind == TrackerKind::kBotSort)
      return make_two_stage_tracker(config_, std::move(ids), cls);
    return make_sort_tracker(config_, std::move(ids), cls);
  }
  // False when the class has no sub-tracker and max_classes are in use (its detections are dropped).
  bool sub_for(int cls) {
    if (subs_.count(cls) != 0U) return true;
    if (subs_.size() >= static_cast<std::size_t>(std::max(1, config_.max_classes))) return false;
    subs_.emplace(cls, make_sub(cls, ids_));
    return true;
  }
  void aggregate_stats() {
    const std::uint64_t frames = stats_.frames;
    stats_ = TrackerStats{};
    stats_.frames = frames;
    for (const auto& [cls, sub] : subs_) {
      const TrackerStats& s = sub->stats();
      stats_.tracks_created += s.tracks_created;
      stats_.rcm_matches += s.rcm_matches;
      stats_.radar_keepalive_frames += s.radar_keepalive_frames;
      stats_.fusion_coast_frames += s.fusion_coast_frames;
      stats_.fusion_relaxed_matches += s.fusion_relaxed_matches;
      stats_.fusion_coast_holds += s.fusion_coast_holds;
      stats_.fusion_revivals += s.fusion_revivals;
      stats_.invalid_detections = std::max(stats_.invalid_detections, s.invalid_detections);
      stats_.out_of_order_frames = std::max(stats_.out_of_order_frames, s.out_of_order_frames);
      stats_.capped_frames += s.capped_frames;
    }
    stats_.dropped_class_detections = dropped_class_detections_;
  }

  TrackerConfig config_;
  std::shared_ptr<IdCounter> ids_;
  std::map<int, std::unique_ptr<Tracker>> subs_;
  TrackerStats stats_;
  std::uint64_t dropped_class_detections_ = 0;
};

}  // namespace

std::unique_ptr<Tracker> make_per_class_tracker(const TrackerConfig& config) {
  return std::make_unique<PerClassTracker>(config);
}

}  // namespace detail

Expected<std::unique_ptr<Tracker>> make_tracker(const TrackerConfig& config) {
  USVT_RETURN_IF_ERROR(validate(config));
  if (config.per_class) return detail::make_per_class_tracker(config);
  auto ids = std::make_shared<detail::IdCounter>();
  if (config.kind == TrackerKind::kByteTrack || config.kind == TrackerKind::kBotSort)
    return detail::make_two_stage_tracker(config, ids, detail::kAllClasses);
  return detail::make_sort_tracker(config, ids, detail::kAllClasses);
}

}  // namespace usvt::track
