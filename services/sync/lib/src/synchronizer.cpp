#include "usvt/sync/synchronizer.hpp"

#include <algorithm>
#include <cstdlib>

#include "usvt/common/log.hpp"
#include "usvt/sync/calibration_source.hpp"
#include "usvt/sync/radar_points.hpp"

namespace usvt::sync {

namespace {

// Log the 1st, 10th, 100th, ... occurrence of a kind of event.
bool log_worthy(std::uint64_t count) {
  while (count >= 10 && count % 10 == 0)
    count /= 10;
  return count == 1;
}

template <typename Entry, typename StampOf>
std::size_t lower_index(const std::vector<Entry>& v, std::int64_t stamp_ns, StampOf stamp_of) {
  auto it = std::lower_bound(v.begin(), v.end(), stamp_ns,
                             [&](const Entry& e, std::int64_t t) { return stamp_of(e) < t; });
  return static_cast<std::size_t>(it - v.begin());
}

}  // namespace

const char* to_string(Stream stream) {
  switch (stream) {
    case Stream::kCamera:
      return "camera";
    case Stream::kRadar:
      return "radar";
    case Stream::kGps:
      return "gps";
    case Stream::kImu:
      return "imu";
  }
  return "?";
}

Synchronizer::Synchronizer(const SyncConfig& config) : config_(config), pose_(config) {}

Status Synchronizer::set_calibration(const Calibration& calib) {
  USVT_RETURN_IF_ERROR(validate_calibration(calib));
  auto model = geometry::CameraModel::from_calibration(calib);
  if (!model) return model.status();
  camera_.emplace(std::move(*model));
  calibration_offset_ns_ = calib.radar_time_offset_ns;
  ++calibration_revision_;
  log::get().info("sync: calibration revision {} from {} (radar time offset {} ns)", calibration_revision_,
                  calib.source, calib.radar_time_offset_ns);
  return Status::ok();
}

std::int64_t Synchronizer::radar_time_offset_ns() const {
  return config_.use_calibration_time_offset ? calibration_offset_ns_ : config_.radar_time_offset_ns;
}

void Synchronizer::set_expected_streams(bool radar, bool gps, bool imu) {
  states_[static_cast<int>(Stream::kRadar)].expected = radar;
  states_[static_cast<int>(Stream::kGps)].expected = gps;
  states_[static_cast<int>(Stream::kImu)].expected = imu;
}

void Synchronizer::mark_end_of_stream(Stream stream) {
  states_[static_cast<int>(stream)].ended = true;
  log::get().info("sync: end of the {} stream", to_string(stream));
}

void Synchronizer::note(std::uint64_t& counter, Stream stream, const char* what, std::int64_t stamp_ns) {
  ++counter;
  if (log_worthy(counter)) {
    log::get().warn("sync: {} {} stamp {} ns (occurrence {})", to_string(stream), what, stamp_ns, counter);
  }
}

Synchronizer::Arrival Synchronizer::classify(Stream stream, std::int64_t stamp_ns, bool duplicate,
                                             bool too_old) {
  StreamState& st = states_[static_cast<int>(stream)];
  StreamCounters& c = counters_.stream(stream);
  ++c.received;
  Arrival arrival = Arrival::kAccept;
  if (st.has_newest) {
    if (stamp_ns < st.newest_ns - config_.jump_threshold_ns) {
      note(c.jumps_backward, stream, "jumped backward to", stamp_ns);
      arrival = Arrival::kNewEpoch;
    } else if (duplicate) {
      note(c.duplicates, stream, "duplicate", stamp_ns);
      return Arrival::kDrop;
    } else if (stamp_ns < st.newest_ns) {
      if (too_old) {
        note(c.late_dropped, stream, "too late, dropped,", stamp_ns);
        return Arrival::kDrop;
      }
      note(c.out_of_order, stream, "out of order", stamp_ns);
    } else if (stamp_ns > st.newest_ns + config_.jump_threshold_ns) {
      note(c.jumps_forward, stream, "jumped forward to", stamp_ns);
    }
  }
  if (arrival == Arrival::kNewEpoch || !st.has_newest || stamp_ns > st.newest_ns) st.newest_ns = stamp_ns;
  st.has_newest = true;
  ++c.accepted;
  return arrival;
}

void Synchronizer::push_camera(const CameraFrameMeta& frame) {
  if (!sequence_.empty() && frame.sequence != sequence_ && !pending_.empty()) {
    note(counters_.sequence_changes, Stream::kCamera,
         ("sequence changed to '" + frame.sequence + "' at").c_str(), frame.stamp_ns);
    release_all_pending(kSyncForcedRelease, true);
  }
  sequence_ = frame.sequence;
  const std::size_t at =
      lower_index(pending_, frame.stamp_ns, [](const CameraFrameMeta& m) { return m.stamp_ns; });
  const bool duplicate = (at < pending_.size() && pending_[at].stamp_ns == frame.stamp_ns) ||
                         (has_released_ && frame.stamp_ns == last_released_ns_);
  const bool too_old = has_released_ && frame.stamp_ns < last_released_ns_;
  switch (classify(Stream::kCamera, frame.stamp_ns, duplicate, too_old)) {
    case Arrival::kDrop:
      return;
    case Arrival::kNewEpoch:
      // The buffered sensor data may belong to the new epoch already: no pruning by the old frames' stamps.
      release_all_pending(kSyncForcedRelease, false);
      has_released_ = false;
      pending_.push_back(frame);
      break;
    case Arrival::kAccept:
      pending_.insert(pending_.begin() + static_cast<std::ptrdiff_t>(at), frame);
      break;
  }
  while (pending_.size() > config_.max_pending_frames) {
    ++counters_.forced_releases;
    const CameraFrameMeta oldest = pending_.front();
    pending_.erase(pending_.begin());
    ready_.push_back(build(oldest, kSyncForcedRelease));
    has_released_ = true;
    last_released_ns_ = oldest.stamp_ns;
    prune_after_release(oldest.stamp_ns);
  }
}

void Synchronizer::push_radar(const RadarScan& scan) {
  push_radar(RadarScan(scan));
}

void Synchronizer::push_radar(RadarScan&& scan) {
  const auto stamp_of = [](const RadarEntry& e) { return e.scan.stamp_ns; };
  const std::size_t at = lower_index(radar_, scan.stamp_ns, stamp_of);
  const bool duplicate = at < radar_.size() && radar_[at].scan.stamp_ns == scan.stamp_ns;
  // A scan older than the last released frame minus the tolerance can pair with no future frame.
  const bool too_old =
      has_released_ && scan.stamp_ns + radar_time_offset_ns() < last_released_ns_ - config_.tolerance_ns;
  switch (classify(Stream::kRadar, scan.stamp_ns, duplicate, too_old)) {
    case Arrival::kDrop:
      return;
    case Arrival::kNewEpoch:
      while (!radar_.empty())
        drop_radar_entry(radar_.size() - 1);
      break;
    case Arrival::kAccept:
      break;
  }
  accept_radar(std::move(scan));
}

void Synchronizer::accept_radar(RadarScan&& scan) {
  const auto stamp_of = [](const RadarEntry& e) { return e.scan.stamp_ns; };
  const std::size_t at = lower_index(radar_, scan.stamp_ns, stamp_of);
  radar_.insert(radar_.begin() + static_cast<std::ptrdiff_t>(at), RadarEntry{std::move(scan), false});
  while (radar_.size() > config_.max_radar_scans) {
    ++counters_.stream(Stream::kRadar).overflow_dropped;
    drop_radar_entry(0);
  }
}

void Synchronizer::drop_radar_entry(std::size_t index) {
  if (!radar_[index].paired) ++counters_.radar_scans_unpaired;
  radar_.erase(radar_.begin() + static_cast<std::ptrdiff_t>(index));
}

void Synchronizer::push_gps(const GpsFix& fix) {
  const bool too_old = false;  // an old fix still refines nothing released, but it is harmless to keep
  switch (classify(Stream::kGps, fix.stamp_ns, pose_.has_gps_stamp(fix.stamp_ns), too_old)) {
    case Arrival::kDrop:
      return;
    case Arrival::kNewEpoch:
      pose_.clear_gps();
      break;
    case Arrival::kAccept:
      break;
  }
  if (!pose_.add_gps(fix)) {
    StreamCounters& c = counters_.stream(Stream::kGps);
    --c.accepted;
    note(c.invalid, Stream::kGps, "invalid fix", fix.stamp_ns);
  }
}

void Synchronizer::push_imu(const ImuSample& sample) {
  switch (classify(Stream::kImu, sample.stamp_ns, pose_.has_imu_stamp(sample.stamp_ns), false)) {
    case Arrival::kDrop:
      return;
    case Arrival::kNewEpoch:
      pose_.clear_imu();
      break;
    case Arrival::kAccept:
      break;
  }
  if (!pose_.add_imu(sample)) {
    StreamCounters& c = counters_.stream(Stream::kImu);
    --c.accepted;
    note(c.invalid, Stream::kImu, "invalid sample", sample.stamp_ns);
  }
}

bool Synchronizer::radar_final(std::int64_t frame_ns) const {
  const StreamState& st = states_[static_cast<int>(Stream::kRadar)];
  if (!st.expected || st.ended) return true;
  // A later scan is further than tolerance from the frame, so none closer can come.
  return st.has_newest && st.newest_ns + radar_time_offset_ns() >= frame_ns + config_.tolerance_ns;
}

bool Synchronizer::radar_within_tolerance(std::int64_t frame_ns) const {
  const std::int64_t offset = radar_time_offset_ns();
  for (const auto& entry : radar_) {
    const std::int64_t on_camera_clock = entry.scan.stamp_ns + offset;
    if (on_camera_clock > frame_ns + config_.tolerance_ns) break;
    if (on_camera_clock >= frame_ns - config_.tolerance_ns) return true;
  }
  return false;
}

bool Synchronizer::pose_stream_final(Stream stream, std::int64_t frame_ns) const {
  const StreamState& st = states_[static_cast<int>(stream)];
  if (!st.expected || st.ended) return true;
  return st.has_newest && st.newest_ns >= frame_ns;
}

std::vector<SyncedFrame> Synchronizer::poll(std::int64_t now_ns, bool lockstep) {
  std::vector<SyncedFrame> out = std::move(ready_);
  ready_.clear();
  while (!pending_.empty()) {
    const CameraFrameMeta& meta = pending_.front();
    const std::int64_t t = meta.stamp_ns;
    const bool radar_done = radar_final(t);
    const bool pose_done = pose_stream_final(Stream::kGps, t) && pose_stream_final(Stream::kImu, t);
    bool release = false;
    std::uint32_t flags = 0;
    if (lockstep) {
      release = radar_done && pose_done;
    } else {
      const bool radar_ok = radar_done || (config_.live_causal_radar && radar_within_tolerance(t));
      const bool exact = radar_ok && (pose_done || !config_.live_wait_for_pose);
      const std::int64_t deadline = (meta.receive_ns != 0 ? meta.receive_ns : t) + config_.live_max_wait_ns;
      release = exact || now_ns >= deadline;
      if (!exact && release) ++counters_.live_timeouts;
      if (!radar_ok && release) flags |= kSyncLateRadar;
    }
    if (!release) break;
    out.push_back(build(meta, flags));
    has_released_ = true;
    last_released_ns_ = t;
    pending_.erase(pending_.begin());
    prune_after_release(t);
  }
  return out;
}

std::vector<SyncedFrame> Synchronizer::flush() {
  release_all_pending(kSyncForcedRelease, true);
  std::vector<SyncedFrame> out = std::move(ready_);
  ready_.clear();
  return out;
}

void Synchronizer::release_all_pending(std::uint32_t extra_flags, bool prune) {
  for (const CameraFrameMeta& meta : pending_) {
    ++counters_.forced_releases;
    ready_.push_back(build(meta, extra_flags));
    has_released_ = true;
    last_released_ns_ = meta.stamp_ns;
  }
  if (prune && !pending_.empty()) prune_after_release(pending_.back().stamp_ns);
  pending_.clear();
}

void Synchronizer::reset() {
  pending_.clear();
  while (!radar_.empty())
    drop_radar_entry(radar_.size() - 1);
  pose_.reset();
  for (StreamState& st : states_) {
    st.ended = false;
    st.has_newest = false;
    st.newest_ns = 0;
  }
  sequence_.clear();
  has_released_ = false;
  last_released_ns_ = 0;
}

void Synchronizer::prune_after_release(std::int64_t frame_ns) {
  const std::int64_t offset = radar_time_offset_ns();
  while (!radar_.empty() && radar_.front().scan.stamp_ns + offset < frame_ns - config_.tolerance_ns) {
    drop_radar_entry(0);
  }
  pose_.prune_before(frame_ns);
}

SyncedFrame Synchronizer::build(const CameraFrameMeta& meta, std::uint32_t extra_flags) {
  SyncedFrame out;
  out.sequence = meta.sequence;
  out.frame = meta.frame;
  out.stamp_ns = meta.stamp_ns;
  out.camera_seq = meta.camera_seq;
  out.flags = extra_flags;
  out.calibration_revision = camera_ ? calibration_revision_ : 0;
  ++counters_.frames_released;
  if ((extra_flags & kSyncLateRadar) != 0) ++counters_.late_radar;

  // Nearest scan within tolerance; the earlier one on a tie (radar_ is sorted, so keep the first best).
  const std::int64_t offset = radar_time_offset_ns();
  RadarEntry* best = nullptr;
  std::int64_t best_distance = 0;
  const std::size_t first = lower_index(radar_, meta.stamp_ns - config_.tolerance_ns - offset,
                                        [](const RadarEntry& e) { return e.scan.stamp_ns; });
  for (std::size_t i = first; i < radar_.size(); ++i) {
    const std::int64_t on_camera_clock = radar_[i].scan.stamp_ns + offset;
    const std::int64_t distance = std::llabs(on_camera_clock - meta.stamp_ns);
    if (on_camera_clock > meta.stamp_ns + config_.tolerance_ns) break;
    if (distance <= config_.tolerance_ns && (best == nullptr || distance < best_distance)) {
      best = &radar_[i];
      best_distance = distance;
    }
  }
  if (best != nullptr) {
    best->paired = true;
    out.radar_stamp_ns = best->scan.stamp_ns + offset;
    out.radar_frame = best->scan.frame;
    out.time_offset_ns = meta.stamp_ns - out.radar_stamp_ns;
    out.points = best->scan.points;
  } else {
    out.flags |= kSyncRadarLess;
    ++counters_.radar_less;
  }

  const PoseEstimate pose = pose_.estimate(meta.stamp_ns);
  out.ego = pose.pose;
  if (!pose.pose.position_valid && !pose.pose.attitude_valid) {
    out.flags |= kSyncNoPose;
    ++counters_.no_pose;
  } else if (pose.extrapolated) {
    out.flags |= kSyncPoseExtrapolated;
    ++counters_.pose_extrapolated;
  }

  Eigen::Vector3d ego_radar = Eigen::Vector3d::Zero();
  const bool can_compensate = config_.compensate_doppler && pose.velocity_valid && pose.pose.attitude_valid;
  if (can_compensate) ego_radar = ego_velocity_in_radar(pose, config_.radar_yaw_in_body_deg);
  const geometry::CameraModel* camera = (config_.project_points && camera_) ? &*camera_ : nullptr;
  if (!camera_) {
    out.flags |= kSyncNoCalibration;
    ++counters_.no_calibration;
  }
  const PointStats stats = prepare_radar_points(out.points, can_compensate ? &ego_radar : nullptr, camera);
  if (stats.comp_velocity_computed > 0) out.flags |= kSyncCompVelocityComputed;
  counters_.non_finite_points_dropped += stats.non_finite_dropped;
  counters_.comp_velocity_computed += stats.comp_velocity_computed;
  counters_.points_in_image += stats.in_image;
  counters_.points_behind_camera += stats.behind_camera;
  counters_.points_outside_image += stats.outside_image;
  if (stats.non_finite_dropped > 0 && log_worthy(++counters_.frames_with_dropped_points)) {
    log::get().warn("sync: frame {} of '{}': {} non-finite radar points dropped ({} in all)", meta.frame,
                    meta.sequence, stats.non_finite_dropped, counters_.non_finite_points_dropped);
  }
  return out;
}

}  // namespace usvt::sync
