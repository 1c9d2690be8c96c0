#include "convert.hpp"

#include <cstring>

#include "usvt/ingest/ros2_decode.hpp"

namespace usvt::ros2_bridge {
namespace {

char* dup(const std::string& s) {
  return dds_string_dup(s.c_str());
}

// A sequence of `n` zeroed elements allocated as Cyclone frees it (DDS_FREE_CONTENTS).
template <typename Seq, typename Element>
void allocate(Seq& seq, std::uint32_t n) {
  seq._length = n;
  seq._maximum = n;
  seq._release = true;
  seq._buffer = n == 0 ? nullptr : static_cast<Element*>(dds_alloc(sizeof(Element) * n));
  if (seq._buffer != nullptr) std::memset(seq._buffer, 0, sizeof(Element) * n);
}

void to_detection(const usvt_msg_Track& t, const std_msgs_msg_dds__Header_& header,
                  vision_msgs_msg_dds__Detection2D_& d) {
  d.header.stamp = header.stamp;
  d.header.frame_id = dds_string_dup(header.frame_id);
  allocate<decltype(d.results), vision_msgs_msg_dds__ObjectHypothesisWithPose_>(d.results, 1);
  vision_msgs_msg_dds__ObjectHypothesisWithPose_& h = d.results._buffer[0];
  h.hypothesis.class_id = dup(class_name(t.class_id));
  h.hypothesis.score = t.score;
  h.pose.pose.orientation.w = 1.0;  // no pose estimate: identity, zero covariance
  d.bbox.center.position.x = t.box.left_px + 0.5 * t.box.width_px;
  d.bbox.center.position.y = t.box.top_px + 0.5 * t.box.height_px;
  d.bbox.center.theta = 0.0;
  d.bbox.size_x = t.box.width_px;
  d.bbox.size_y = t.box.height_px;
  d.id = dup(std::to_string(t.id));
}

void to_track(const usvt_msg_Track& t, usvt_msgs_msg_dds__Track_& o) {
  o.id = t.id;
  o.class_id = t.class_id;
  o.class_name = dup(class_name(t.class_id));
  o.score = t.score;
  o.left_px = t.box.left_px;
  o.top_px = t.box.top_px;
  o.width_px = t.box.width_px;
  o.height_px = t.box.height_px;
  o.velocity_u_pxps = t.velocity_u_pxps;
  o.velocity_v_pxps = t.velocity_v_pxps;
  o.state = static_cast<std::uint8_t>(t.state);
  o.radar_supported = t.radar_supported;
  o.radar_velocity_x_mps = t.radar_velocity_x_mps;
  o.radar_velocity_y_mps = t.radar_velocity_y_mps;
  o.age_frames = t.age_frames;
  o.hits = t.hits;
  o.radar_position_valid = t.radar_position_valid;
  o.range_m = t.range_m;
  o.bearing_deg = t.bearing_deg;
  o.radar_x_m = t.radar_x_m;
  o.radar_y_m = t.radar_y_m;
  o.world_valid = t.world.valid;
  o.east_m = t.world.east_m;
  o.north_m = t.world.north_m;
  o.velocity_east_mps = t.world.velocity_east_mps;
  o.velocity_north_mps = t.world.velocity_north_mps;
  o.speed_mps = t.world.speed_mps;
  o.course_deg = t.world.course_deg;
  o.geodetic_valid = t.world.geodetic_valid;
  o.latitude_deg = t.world.latitude_deg;
  o.longitude_deg = t.world.longitude_deg;
}

void to_cluster(const usvt_msg_RadarCluster& c, usvt_msgs_msg_dds__Cluster_& o) {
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
  o.velocity_valid = (c.flags & usvt_msg_CLUSTER_VELOCITY_VALID) != 0;
  o.velocity_x_mps = c.velocity_x_mps;
  o.velocity_y_mps = c.velocity_y_mps;
  o.direction_deg = c.direction_deg;
  o.extent_length_m = c.extent_length_m;
  o.extent_width_m = c.extent_width_m;
  o.extent_yaw_deg = c.extent_yaw_deg;
  o.image_box_valid = (c.flags & usvt_msg_CLUSTER_IMAGE_BOX_VALID) != 0;
  o.image_left_px = c.image_box.left_px;
  o.image_top_px = c.image_box.top_px;
  o.image_width_px = c.image_box.width_px;
  o.image_height_px = c.image_box.height_px;
  o.class_hint = c.class_hint;
}

}  // namespace

std::string class_name(int class_id) {
  switch (class_id) {
    case 0:
      return "ship";
    case 1:
      return "boat";
    case 2:
      return "vessel";
    case 3:
      return "unknown";
    default:
      return "class_" + std::to_string(class_id);
  }
}

void fill_header(const usvt_msg_Header& in, const std::string& frame_id, std_msgs_msg_dds__Header_& out) {
  const ingest::ros2::Time t = ingest::ros2::from_ns(in.stamp_ns);
  out.stamp.sec = t.sec;
  out.stamp.nanosec = t.nanosec;
  out.frame_id = dup(frame_id);
}

void to_detections(const usvt_msg_TrackList& in, const Frames& frames,
                   vision_msgs_msg_dds__Detection2DArray_& out) {
  fill_header(in.header, frames.camera, out.header);
  allocate<decltype(out.detections), vision_msgs_msg_dds__Detection2D_>(out.detections, in.tracks._length);
  for (std::uint32_t i = 0; i < in.tracks._length; ++i)
    to_detection(in.tracks._buffer[i], out.header, out.detections._buffer[i]);
}

void to_track_array(const usvt_msg_TrackList& in, const Frames& frames, usvt_msgs_msg_dds__TrackArray_& out) {
  fill_header(in.header, frames.camera, out.header);
  out.sequence_name = dup(in.header.sequence_name);
  out.frame = in.header.frame;
  out.tracker = dup(in.tracker);
  out.rcm = in.rcm;
  out.camera_only = in.camera_only;
  allocate<decltype(out.tracks), usvt_msgs_msg_dds__Track_>(out.tracks, in.tracks._length);
  for (std::uint32_t i = 0; i < in.tracks._length; ++i)
    to_track(in.tracks._buffer[i], out.tracks._buffer[i]);
}

void to_cluster_array(const usvt_msg_RadarClusters& in, const Frames& frames,
                      usvt_msgs_msg_dds__ClusterArray_& out) {
  fill_header(in.header, frames.radar, out.header);
  out.sequence_name = dup(in.header.sequence_name);
  out.frame = in.header.frame;
  out.radar_less = in.radar_less;
  out.input_points = in.input_points;
  allocate<decltype(out.clusters), usvt_msgs_msg_dds__Cluster_>(out.clusters, in.clusters._length);
  for (std::uint32_t i = 0; i < in.clusters._length; ++i)
    to_cluster(in.clusters._buffer[i], out.clusters._buffer[i]);
}

}  // namespace usvt::ros2_bridge
