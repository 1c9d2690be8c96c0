#pragma once
// The ROS 2 message types of idl/ros2 for usvt's typed endpoints (usvt/dds/endpoint.hpp), and the QoS ROS 2
// nodes use: rclcpp's sensor-data profile (best effort) and default profile (reliable), both volatile and
// keep-last, with ROS 2's plain CDR (XCDR1) as the data representation.

#include "builtin_interfaces.h"
#include "geometry_msgs.h"
#include "sensor_msgs.h"
#include "std_msgs.h"
#include "usvt/dds/endpoint.hpp"
#include "usvt_msgs.h"
#include "vision_msgs.h"

#define USVT_ROS2_TYPE_SUPPORT(CTYPE)                                           \
  template <>                                                                   \
  struct usvt::dds::TypeSupport<CTYPE> {                                        \
    static const dds_topic_descriptor_t* descriptor() { return &CTYPE##_desc; } \
  };

USVT_ROS2_TYPE_SUPPORT(sensor_msgs_msg_dds__PointCloud2_)
USVT_ROS2_TYPE_SUPPORT(sensor_msgs_msg_dds__Image_)
USVT_ROS2_TYPE_SUPPORT(sensor_msgs_msg_dds__CompressedImage_)
USVT_ROS2_TYPE_SUPPORT(sensor_msgs_msg_dds__NavSatFix_)
USVT_ROS2_TYPE_SUPPORT(sensor_msgs_msg_dds__Imu_)
USVT_ROS2_TYPE_SUPPORT(vision_msgs_msg_dds__Detection2DArray_)
USVT_ROS2_TYPE_SUPPORT(usvt_msgs_msg_dds__TrackArray_)
USVT_ROS2_TYPE_SUPPORT(usvt_msgs_msg_dds__ClusterArray_)

namespace usvt::ros2 {

inline constexpr int kSensorDataDepth = 5;  // rclcpp::SensorDataQoS
inline constexpr int kDefaultDepth = 10;    // rclcpp's default QoS

// Readers accept XCDR1 (what ROS 2 writes) and XCDR2; writers write XCDR1 only, so ROS 2's deserialisers
// (which know no XCDR2) read every sample.
inline dds::QosPtr make_qos(bool reliable, int depth, bool for_writer) {
  dds::QosPtr qos(dds_create_qos());
  if (reliable) {
    dds_qset_reliability(qos.get(), DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  } else {
    dds_qset_reliability(qos.get(), DDS_RELIABILITY_BEST_EFFORT, 0);
  }
  dds_qset_durability(qos.get(), DDS_DURABILITY_VOLATILE);
  dds_qset_history(qos.get(), DDS_HISTORY_KEEP_LAST, depth);
#ifdef DDS_DATA_REPRESENTATION_XCDR1
  if (for_writer) {
    const dds_data_representation_id_t xcdr1[] = {DDS_DATA_REPRESENTATION_XCDR1};
    dds_qset_data_representation(qos.get(), 1, xcdr1);
  } else {
    const dds_data_representation_id_t both[] = {DDS_DATA_REPRESENTATION_XCDR1,
                                                 DDS_DATA_REPRESENTATION_XCDR2};
    dds_qset_data_representation(qos.get(), 2, both);
  }
#else
  (void)for_writer;  // Cyclone before 0.10 writes plain CDR only
#endif
  return qos;
}

}  // namespace usvt::ros2
