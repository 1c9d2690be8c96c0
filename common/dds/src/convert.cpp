#include "usvt/dds/convert.hpp"

#include <cstring>

namespace usvt::dds {

namespace {

template <typename Seq, typename Elem>
void borrow(Seq& seq, std::vector<Elem>& storage) {
  seq._buffer = storage.data();
  seq._length = seq._maximum = static_cast<uint32_t>(storage.size());
  seq._release = false;
}

usvt_msg_Box2D to_box(const BoxTlwh& b) {
  return {b.left, b.top, b.width, b.height};
}
BoxTlwh from_box(const usvt_msg_Box2D& b) {
  return {b.left_px, b.top_px, b.width_px, b.height_px};
}

}  // namespace

void fill_header(usvt_msg_Header& header, const std::string& sequence, std::uint32_t frame,
                 std::int64_t stamp_ns, const Stamping& stamping) {
  copy_string(header.sequence_name, sequence);
  header.frame = frame;
  header.seq = stamping.seq;
  header.stamp_ns = stamp_ns;
  header.source_stamp_ns = stamping.source_stamp_ns;
}

void to_message(const CameraFrame& frame, const Stamping& stamping, usvt_msg_CameraImage& out) {
  std::memset(&out, 0, sizeof(out));
  fill_header(out.header, frame.sequence, frame.frame, frame.stamp_ns, stamping);
  copy_string(out.camera_id, "camera0");
  out.encoding = frame.encoding == ImageEncoding::kJpeg ? usvt_msg_ENCODING_JPEG : usvt_msg_ENCODING_BGR8;
  out.width_px = frame.width_px;
  out.height_px = frame.height_px;
  out.data._buffer = const_cast<std::uint8_t*>(frame.data.data());
  out.data._length = out.data._maximum = static_cast<uint32_t>(frame.data.size());
  out.data._release = false;
}

CameraFrame from_message(const usvt_msg_CameraImage& msg) {
  CameraFrame f;
  f.sequence = msg.header.sequence_name;
  f.frame = msg.header.frame;
  f.stamp_ns = msg.header.stamp_ns;
  f.encoding = msg.encoding == usvt_msg_ENCODING_JPEG ? ImageEncoding::kJpeg : ImageEncoding::kBgr8;
  f.width_px = msg.width_px;
  f.height_px = msg.height_px;
  f.data.assign(msg.data._buffer, msg.data._buffer + msg.data._length);
  return f;
}

void to_message(const RadarPoint& p, usvt_msg_RadarPoint& o) {
  o.range_m = p.range_m;
  o.doppler_mps = p.doppler_mps;
  o.azimuth_deg = p.azimuth_deg;
  o.elevation_deg = p.elevation_deg;
  o.power_db = p.power_db;
  o.x_m = p.x_m;
  o.y_m = p.y_m;
  o.z_m = p.z_m;
  o.comp_height_m = p.comp_height_m;
  o.comp_velocity_mps = p.comp_velocity_mps;
  o.u_px = p.u_px;
  o.v_px = p.v_px;
  o.label = p.label;
  o.instance = p.instance;
  o.flags = p.flags;
}

RadarPoint from_message(const usvt_msg_RadarPoint& o) {
  RadarPoint p;
  p.range_m = o.range_m;
  p.doppler_mps = o.doppler_mps;
  p.azimuth_deg = o.azimuth_deg;
  p.elevation_deg = o.elevation_deg;
  p.power_db = o.power_db;
  p.x_m = o.x_m;
  p.y_m = o.y_m;
  p.z_m = o.z_m;
  p.comp_height_m = o.comp_height_m;
  p.comp_velocity_mps = o.comp_velocity_mps;
  p.u_px = o.u_px;
  p.v_px = o.v_px;
  p.label = o.label;
  p.instance = o.instance;
  p.flags = o.flags;
  return p;
}

void to_message(const RadarScan& scan, const Stamping& stamping, RadarScanMessage& out) {
  std::memset(&out.msg, 0, sizeof(out.msg));
  fill_header(out.msg.header, scan.sequence, scan.frame, scan.stamp_ns, stamping);
  copy_string(out.msg.radar_id, "radar0");
  out.points.resize(scan.points.size());
  for (std::size_t i = 0; i < scan.points.size(); ++i)
    to_message(scan.points[i], out.points[i]);
  borrow(out.msg.points, out.points);
}

RadarScan from_message(const usvt_msg_RadarScan& msg) {
  RadarScan scan;
  scan.sequence = msg.header.sequence_name;
  scan.frame = msg.header.frame;
  scan.stamp_ns = msg.header.stamp_ns;
  scan.points.reserve(msg.points._length);
  for (uint32_t i = 0; i < msg.points._length; ++i)
    scan.points.push_back(from_message(msg.points._buffer[i]));
  return scan;
}

void to_message(const GpsFix& fix, const std::string& sequence, const Stamping& stamping,
                usvt_msg_GpsFix& out) {
  std::memset(&out, 0, sizeof(out));
  fill_header(out.header, sequence, 0, fix.stamp_ns, stamping);
  out.latitude_deg = fix.latitude_deg;
  out.longitude_deg = fix.longitude_deg;
  out.altitude_m = fix.altitude_m;
  out.satellites = static_cast<uint16_t>(fix.satellites);
  out.true_heading_deg = fix.true_heading_deg;
  out.magnetic_heading_deg = fix.magnetic_heading_deg;
  out.ground_speed_mps = fix.ground_speed_mps;
  out.valid = fix.valid;
}

GpsFix from_message(const usvt_msg_GpsFix& msg) {
  GpsFix f;
  f.stamp_ns = msg.header.stamp_ns;
  f.latitude_deg = msg.latitude_deg;
  f.longitude_deg = msg.longitude_deg;
  f.altitude_m = msg.altitude_m;
  f.satellites = msg.satellites;
  f.true_heading_deg = msg.true_heading_deg;
  f.magnetic_heading_deg = msg.magnetic_heading_deg;
  f.ground_speed_mps = msg.ground_speed_mps;
  f.valid = msg.valid;
  return f;
}

void to_message(const ImuSample& imu, const std::string& sequence, const Stamping& stamping,
                usvt_msg_ImuSample& out) {
  std::memset(&out, 0, sizeof(out));
  fill_header(out.header, sequence, 0, imu.stamp_ns, stamping);
  out.pitch_deg = imu.pitch_deg;
  out.roll_deg = imu.roll_deg;
  out.yaw_deg = imu.yaw_deg;
  out.angular_velocity_x_radps = imu.angular_velocity_radps[0];
  out.angular_velocity_y_radps = imu.angular_velocity_radps[1];
  out.angular_velocity_z_radps = imu.angular_velocity_radps[2];
  out.linear_velocity_x_mps = imu.linear_velocity_mps[0];
  out.linear_velocity_y_mps = imu.linear_velocity_mps[1];
  out.linear_velocity_z_mps = imu.linear_velocity_mps[2];
  out.magnetic_field_x_ut = imu.magnetic_field_ut[0];
  out.magnetic_field_y_ut = imu.magnetic_field_ut[1];
  out.magnetic_field_z_ut = imu.magnetic_field_ut[2];
}

ImuSample from_message(const usvt_msg_ImuSample& msg) {
  ImuSample s;
  s.stamp_ns = msg.header.stamp_ns;
  s.pitch_deg = msg.pitch_deg;
  s.roll_deg = msg.roll_deg;
  s.yaw_deg = msg.yaw_deg;
  s.angular_velocity_radps[0] = msg.angular_velocity_x_radps;
  s.angular_velocity_radps[1] = msg.angular_velocity_y_radps;
  s.angular_velocity_radps[2] = msg.angular_velocity_z_radps;
  s.linear_velocity_mps[0] = msg.linear_velocity_x_mps;
  s.linear_velocity_mps[1] = msg.linear_velocity_y_mps;
  s.linear_velocity_mps[2] = msg.linear_velocity_z_mps;
  s.magnetic_field_ut[0] = msg.magnetic_field_x_ut;
  s.magnetic_field_ut[1] = msg.magnetic_field_y_ut;
  s.magnetic_field_ut[2] = msg.magnetic_field_z_ut;
  return s;
}

void to_message(const Calibration& calib, const std::string& camera_id, std::uint64_t revision,
                usvt_msg_Calibration& out) {
  std::memset(&out, 0, sizeof(out));
  copy_string(out.camera_id, camera_id);
  copy_string(out.source, calib.source);
  out.image_width_px = calib.image_width_px;
  out.image_height_px = calib.image_height_px;
  std::memcpy(out.camera_matrix, calib.camera_matrix.data(), sizeof(out.camera_matrix));
  std::memcpy(out.distortion, calib.distortion.data(), sizeof(out.distortion));
  std::memcpy(out.radar_to_camera, calib.radar_to_camera.data(), sizeof(out.radar_to_camera));
  out.radar_time_offset_ns = calib.radar_time_offset_ns;
  out.revision = revision;
}

Calibration from_message(const usvt_msg_Calibration& msg) {
  Calibration c;
  c.source = msg.source;
  c.image_width_px = msg.image_width_px;
  c.image_height_px = msg.image_height_px;
  std::memcpy(c.camera_matrix.data(), msg.camera_matrix, sizeof(msg.camera_matrix));
  std::memcpy(c.distortion.data(), msg.distortion, sizeof(msg.distortion));
  std::memcpy(c.radar_to_camera.data(), msg.radar_to_camera, sizeof(msg.radar_to_camera));
  c.radar_time_offset_ns = msg.radar_time_offset_ns;
  return c;
}

void to_message(const SyncedFrame& frame, std::uint64_t camera_seq, std::uint64_t calibration_revision,
                const Stamping& stamping, SyncedFrameMessage& out) {
  std::memset(&out.msg, 0, sizeof(out.msg));
  auto& m = out.msg;
  fill_header(m.header, frame.sequence, frame.frame, frame.stamp_ns, stamping);
  m.camera_seq = camera_seq;
  m.radar_stamp_ns = frame.radar_stamp_ns;
  m.radar_frame = frame.radar_frame;
  m.time_offset_ns = frame.time_offset_ns;
  m.flags = frame.flags;
  const auto& e = frame.ego;
  m.ego = {e.east_m,
           e.north_m,
           e.up_m,
           e.yaw_deg,
           e.pitch_deg,
           e.roll_deg,
           e.velocity_east_mps,
           e.velocity_north_mps,
           e.velocity_up_mps,
           e.position_valid,
           e.attitude_valid,
           e.angular_velocity_radps[0],
           e.angular_velocity_radps[1],
           e.angular_velocity_radps[2],
           e.rates_valid,
           e.stamp_ns,
           e.origin_valid,
           e.origin_latitude_deg,
           e.origin_longitude_deg,
           e.origin_altitude_m};
  m.calibration_revision = calibration_revision;
  out.points.resize(frame.points.size());
  for (std::size_t i = 0; i < frame.points.size(); ++i)
    to_message(frame.points[i], out.points[i]);
  borrow(m.points, out.points);
}

EgoPose from_message(const usvt_msg_EgoPose& m) {
  return {m.east_m,
          m.north_m,
          m.up_m,
          m.yaw_deg,
          m.pitch_deg,
          m.roll_deg,
          m.velocity_east_mps,
          m.velocity_north_mps,
          m.velocity_up_mps,
          m.position_valid,
          m.attitude_valid,
          {m.angular_velocity_x_radps, m.angular_velocity_y_radps, m.angular_velocity_z_radps},
          m.rates_valid,
          m.stamp_ns,
          m.origin_valid,
          m.origin_latitude_deg,
          m.origin_longitude_deg,
          m.origin_altitude_m};
}

SyncedFrame from_message(const usvt_msg_SyncedFrame& m) {
  SyncedFrame f;
  f.sequence = m.header.sequence_name;
  f.frame = m.header.frame;
  f.stamp_ns = m.header.stamp_ns;
  f.radar_stamp_ns = m.radar_stamp_ns;
  f.radar_frame = m.radar_frame;
  f.time_offset_ns = m.time_offset_ns;
  f.flags = m.flags;
  f.ego = from_message(m.ego);
  f.points.reserve(m.points._length);
  for (uint32_t i = 0; i < m.points._length; ++i)
    f.points.push_back(from_message(m.points._buffer[i]));
  return f;
}

void to_message(const FrameDetections& dets, const std::string& backend, const Stamping& stamping,
                DetectionsMessage& out) {
  std::memset(&out.msg, 0, sizeof(out.msg));
  fill_header(out.msg.header, dets.sequence, dets.frame, dets.stamp_ns, stamping);
  copy_string(out.msg.backend, backend);
  out.msg.motion.valid = dets.motion.valid;
  std::memcpy(out.msg.motion.affine, dets.motion.affine.data(), sizeof(out.msg.motion.affine));
  out.detections.resize(dets.detections.size());
  for (std::size_t i = 0; i < dets.detections.size(); ++i) {
    const auto& d = dets.detections[i];
    out.detections[i] = {to_box(d.box), static_cast<int16_t>(d.class_id), d.score};
  }
  borrow(out.msg.detections, out.detections);
}

FrameDetections from_message(const usvt_msg_Detections2D& msg) {
  FrameDetections f;
  f.sequence = msg.header.sequence_name;
  f.frame = msg.header.frame;
  f.stamp_ns = msg.header.stamp_ns;
  f.motion.valid = msg.motion.valid;
  std::memcpy(f.motion.affine.data(), msg.motion.affine, sizeof(msg.motion.affine));
  for (uint32_t i = 0; i < msg.detections._length; ++i) {
    const auto& d = msg.detections._buffer[i];
    f.detections.push_back({from_box(d.box), d.class_id, d.score});
  }
  return f;
}

void to_message(const FrameClusters& fc, const Stamping& stamping, ClustersMessage& out) {
  std::memset(&out.msg, 0, sizeof(out.msg));
  fill_header(out.msg.header, fc.sequence, fc.frame, fc.stamp_ns, stamping);
  out.msg.radar_less = fc.radar_less;
  out.msg.input_points = fc.input_points;
  out.msg.filtered_points = fc.filtered_points;
  out.clusters.resize(fc.clusters.size());
  for (std::size_t i = 0; i < fc.clusters.size(); ++i) {
    const auto& c = fc.clusters[i];
    auto& o = out.clusters[i];
    o.id = c.id;
    o.centroid_x_m = c.centroid_x_m;
    o.centroid_y_m = c.centroid_y_m;
    o.centroid_z_m = c.centroid_z_m;
    o.range_m = c.range_m;
    o.azimuth_deg = c.azimuth_deg;
    o.point_count = c.point_count;
    o.mean_power_db = c.mean_power_db;
    o.max_power_db = c.max_power_db;
    o.radial_velocity_mps = c.radial_velocity_mps;
    o.velocity_x_mps = c.velocity_x_mps;
    o.velocity_y_mps = c.velocity_y_mps;
    for (int k = 0; k < 3; ++k)
      o.velocity_cov[k] = c.velocity_cov[static_cast<std::size_t>(k)];
    o.direction_deg = c.direction_deg;
    o.extent_length_m = c.extent_length_m;
    o.extent_width_m = c.extent_width_m;
    o.extent_yaw_deg = c.extent_yaw_deg;
    o.image_box = to_box(c.image_box);
    o.class_hint = static_cast<int16_t>(c.class_hint);
    o.flags = c.flags;
  }
  borrow(out.msg.clusters, out.clusters);
}

FrameClusters from_message(const usvt_msg_RadarClusters& msg) {
  FrameClusters f;
  f.sequence = msg.header.sequence_name;
  f.frame = msg.header.frame;
  f.stamp_ns = msg.header.stamp_ns;
  f.radar_less = msg.radar_less;
  f.input_points = msg.input_points;
  f.filtered_points = msg.filtered_points;
  for (uint32_t i = 0; i < msg.clusters._length; ++i) {
    const auto& o = msg.clusters._buffer[i];
    RadarCluster c;
    c.id = o.id;
    c.centroid_x_m = o.centroid_x_m;
    c.centroid_y_m = o.centroid_y_m;
    c.centroid_z_m = o.centroid_z_m;
    c.range_m = o.range_m;
    c.azimuth_deg = o.azimuth_deg;
    c.point_count = o.point_count;
    c.mean_power_db = o.mean_power_db;
    c.max_power_db = o.max_power_db;
    c.radial_velocity_mps = o.radial_velocity_mps;
    c.velocity_x_mps = o.velocity_x_mps;
    c.velocity_y_mps = o.velocity_y_mps;
    for (int k = 0; k < 3; ++k)
      c.velocity_cov[static_cast<std::size_t>(k)] = o.velocity_cov[k];
    c.direction_deg = o.direction_deg;
    c.extent_length_m = o.extent_length_m;
    c.extent_width_m = o.extent_width_m;
    c.extent_yaw_deg = o.extent_yaw_deg;
    c.image_box = from_box(o.image_box);
    c.class_hint = o.class_hint;
    c.flags = o.flags;
    f.clusters.push_back(c);
  }
  return f;
}

namespace {
usvt_msg_TrackState to_message(TrackState s) {
  switch (s) {
    case TrackState::kTentative:
      return usvt_msg_TRACK_TENTATIVE;
    case TrackState::kTracked:
      return usvt_msg_TRACK_TRACKED;
    case TrackState::kLost:
      return usvt_msg_TRACK_LOST;
    case TrackState::kRemoved:
      return usvt_msg_TRACK_REMOVED;
  }
  return usvt_msg_TRACK_TRACKED;
}
TrackState from_message(usvt_msg_TrackState s) {
  switch (s) {
    case usvt_msg_TRACK_TENTATIVE:
      return TrackState::kTentative;
    case usvt_msg_TRACK_TRACKED:
      return TrackState::kTracked;
    case usvt_msg_TRACK_LOST:
      return TrackState::kLost;
    case usvt_msg_TRACK_REMOVED:
      return TrackState::kRemoved;
  }
  return TrackState::kTracked;
}
}  // namespace

void to_message(const std::vector<TrackOutput>& tracks, const std::string& sequence, std::uint32_t frame,
                std::int64_t stamp_ns, const std::string& tracker, bool rcm, bool camera_only,
                const Stamping& stamping, TrackListMessage& out) {
  std::memset(&out.msg, 0, sizeof(out.msg));
  fill_header(out.msg.header, sequence, frame, stamp_ns, stamping);
  copy_string(out.msg.tracker, tracker);
  out.msg.rcm = rcm;
  out.msg.camera_only = camera_only;
  out.tracks.resize(tracks.size());
  for (std::size_t i = 0; i < tracks.size(); ++i) {
    const auto& t = tracks[i];
    auto& o = out.tracks[i];
    o.id = t.id;
    o.class_id = static_cast<int16_t>(t.class_id);
    o.box = to_box(t.box);
    o.score = t.score;
    o.velocity_u_pxps = t.velocity_u_pxps;
    o.velocity_v_pxps = t.velocity_v_pxps;
    o.radar_velocity_x_mps = t.radar_velocity_x_mps;
    o.radar_velocity_y_mps = t.radar_velocity_y_mps;
    o.state = to_message(t.state);
    o.radar_supported = t.radar_supported;
    o.age_frames = t.age_frames;
    o.hits = t.hits;
    o.radar_position_valid = t.radar_position_valid;
    o.range_m = t.range_m;
    o.bearing_deg = t.bearing_deg;
    o.radar_x_m = t.radar_x_m;
    o.radar_y_m = t.radar_y_m;
    const TrackWorld& w = t.world;
    o.world = {w.valid,          w.east_m,       w.north_m,        w.velocity_east_mps, w.velocity_north_mps,
               w.speed_mps,      w.course_deg,   w.position_std_m, w.speed_std_mps,     w.course_std_deg,
               w.geodetic_valid, w.latitude_deg, w.longitude_deg};
  }
  borrow(out.msg.tracks, out.tracks);
}

std::vector<TrackOutput> from_message(const usvt_msg_TrackList& msg) {
  std::vector<TrackOutput> tracks;
  for (uint32_t i = 0; i < msg.tracks._length; ++i) {
    const auto& o = msg.tracks._buffer[i];
    TrackOutput t;
    t.id = o.id;
    t.class_id = o.class_id;
    t.box = from_box(o.box);
    t.score = o.score;
    t.velocity_u_pxps = o.velocity_u_pxps;
    t.velocity_v_pxps = o.velocity_v_pxps;
    t.radar_velocity_x_mps = o.radar_velocity_x_mps;
    t.radar_velocity_y_mps = o.radar_velocity_y_mps;
    t.state = from_message(o.state);
    t.radar_supported = o.radar_supported;
    t.age_frames = o.age_frames;
    t.hits = o.hits;
    t.radar_position_valid = o.radar_position_valid;
    t.range_m = o.range_m;
    t.bearing_deg = o.bearing_deg;
    t.radar_x_m = o.radar_x_m;
    t.radar_y_m = o.radar_y_m;
    const auto& w = o.world;
    t.world = {w.valid,          w.east_m,       w.north_m,        w.velocity_east_mps, w.velocity_north_mps,
               w.speed_mps,      w.course_deg,   w.position_std_m, w.speed_std_mps,     w.course_std_deg,
               w.geodetic_valid, w.latitude_deg, w.longitude_deg};
    tracks.push_back(t);
  }
  return tracks;
}

}  // namespace usvt::dds
