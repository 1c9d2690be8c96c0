#pragma once
// TypeSupport for every usvt message type and the topic names of the pipeline (docs/architecture.md).

#include "calibration.h"
#include "camera.h"
#include "cluster.h"
#include "common.h"
#include "control.h"
#include "detection.h"
#include "health.h"
#include "navigation.h"
#include "radar.h"
#include "sync.h"
#include "track.h"
#include "usvt/dds/endpoint.hpp"

#define USVT_DDS_TYPE_SUPPORT(CTYPE)                                            \
  template <>                                                                   \
  struct usvt::dds::TypeSupport<CTYPE> {                                        \
    static const dds_topic_descriptor_t* descriptor() { return &CTYPE##_desc; } \
  };

USVT_DDS_TYPE_SUPPORT(usvt_msg_CameraImage)
USVT_DDS_TYPE_SUPPORT(usvt_msg_RadarScan)
USVT_DDS_TYPE_SUPPORT(usvt_msg_GpsFix)
USVT_DDS_TYPE_SUPPORT(usvt_msg_ImuSample)
USVT_DDS_TYPE_SUPPORT(usvt_msg_Calibration)
USVT_DDS_TYPE_SUPPORT(usvt_msg_SyncedFrame)
USVT_DDS_TYPE_SUPPORT(usvt_msg_Detections2D)
USVT_DDS_TYPE_SUPPORT(usvt_msg_RadarClusters)
USVT_DDS_TYPE_SUPPORT(usvt_msg_TrackList)
USVT_DDS_TYPE_SUPPORT(usvt_msg_TrackerSnapshot)
USVT_DDS_TYPE_SUPPORT(usvt_msg_StageHealth)
USVT_DDS_TYPE_SUPPORT(usvt_msg_EndOfSequence)
USVT_DDS_TYPE_SUPPORT(usvt_msg_ReplayControl)
USVT_DDS_TYPE_SUPPORT(usvt_msg_SequenceInfo)

namespace usvt::dds::topics {
inline constexpr const char* kCameraImage = "usvt/camera/image";
inline constexpr const char* kRadarScan = "usvt/radar/scan";
inline constexpr const char* kGpsFix = "usvt/gps/fix";
inline constexpr const char* kImuSample = "usvt/imu/sample";
inline constexpr const char* kCalibration = "usvt/calibration";
inline constexpr const char* kSyncedFrame = "usvt/sync/frame";
inline constexpr const char* kDetections = "usvt/detect/detections";
inline constexpr const char* kClusters = "usvt/cluster/clusters";
inline constexpr const char* kTracks = "usvt/track/tracks";
inline constexpr const char* kTrackerSnapshot = "usvt/track/state";
inline constexpr const char* kHealth = "usvt/health";
inline constexpr const char* kEndOfSequence = "usvt/control/end_of_sequence";
inline constexpr const char* kReplayControl = "usvt/control/replay";
inline constexpr const char* kSequenceInfo = "usvt/control/sequence";
}  // namespace usvt::dds::topics
