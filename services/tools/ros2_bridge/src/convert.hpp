#pragma once
// usvt results as ROS 2 messages (usvt-ros2-bridge, docs/ros2.md): track lists as
// vision_msgs/Detection2DArray (camera-frame boxes, the track id in Detection2D.id, the class name and score
// as the one hypothesis) and as usvt_msgs/TrackArray (every member of a usvt track), radar clusters as
// usvt_msgs/ClusterArray. Pure conversions between IDL samples; the outputs own what they allocate
// (dds::Owned frees it).

#include <string>

#include "cluster.h"
#include "track.h"
#include "usvt/ros2/dds.hpp"

namespace usvt::ros2_bridge {

struct Frames {
  std::string camera = "camera";  // header.frame_id of the image-plane messages
  std::string radar = "radar";    // header.frame_id of the cluster messages
};

// "ship", "boat", "vessel", "unknown" for the ObjectClass values 0..3, else "class_<n>".
std::string class_name(int class_id);

// header.stamp from the usvt header's sensor stamp.
void fill_header(const usvt_msg_Header& in, const std::string& frame_id, std_msgs_msg_dds__Header_& out);

void to_detections(const usvt_msg_TrackList& in, const Frames& frames,
                   vision_msgs_msg_dds__Detection2DArray_& out);
void to_track_array(const usvt_msg_TrackList& in, const Frames& frames, usvt_msgs_msg_dds__TrackArray_& out);
void to_cluster_array(const usvt_msg_RadarClusters& in, const Frames& frames,
                      usvt_msgs_msg_dds__ClusterArray_& out);

}  // namespace usvt::ros2_bridge
