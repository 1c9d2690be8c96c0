#pragma once
// Conversions between the stage libraries' value types (usvt/types) and the IDL message types.
// Outgoing messages borrow buffers from a *Message holder (no copies of large payloads beyond one fill);
// incoming ones are copied into value types.

#include <string>
#include <vector>

#include "usvt/dds/types.hpp"
#include "usvt/types/calibration.hpp"
#include "usvt/types/perception.hpp"
#include "usvt/types/sensor.hpp"

namespace usvt::dds {

// Publication bookkeeping a service adds to every sample it writes.
struct Stamping {
  std::uint64_t seq = 0;             // writer's counter, from 1
  std::int64_t source_stamp_ns = 0;  // wall clock when ingest published the originating sample
};

void fill_header(usvt_msg_Header& header, const std::string& sequence, std::uint32_t frame,
                 std::int64_t stamp_ns, const Stamping& stamping);

template <std::size_t N>
void copy_string(char (&dst)[N], const std::string& src) {
  const std::size_t n = src.size() < N - 1 ? src.size() : N - 1;
  for (std::size_t i = 0; i < n; ++i)
    dst[i] = src[i];
  dst[n] = '\0';
}

// --- camera ---------------------------------------------------------------------------------------------
// Borrows frame.data: `frame` must outlive the message.
void to_message(const CameraFrame& frame, const Stamping& stamping, usvt_msg_CameraImage& out);
CameraFrame from_message(const usvt_msg_CameraImage& msg);

// --- radar ----------------------------------------------------------------------------------------------
struct RadarScanMessage {
  usvt_msg_RadarScan msg{};
  std::vector<usvt_msg_RadarPoint> points;
};
void to_message(const RadarScan& scan, const Stamping& stamping, RadarScanMessage& out);
RadarScan from_message(const usvt_msg_RadarScan& msg);
void to_message(const RadarPoint& p, usvt_msg_RadarPoint& out);
RadarPoint from_message(const usvt_msg_RadarPoint& p);

// --- navigation -----------------------------------------------------------------------------------------
void to_message(const GpsFix& fix, const std::string& sequence, const Stamping& stamping,
                usvt_msg_GpsFix& out);
GpsFix from_message(const usvt_msg_GpsFix& msg);
void to_message(const ImuSample& imu, const std::string& sequence, const Stamping& stamping,
                usvt_msg_ImuSample& out);
ImuSample from_message(const usvt_msg_ImuSample& msg);

// --- calibration ----------------------------------------------------------------------------------------
void to_message(const Calibration& calib, const std::string& camera_id, std::uint64_t revision,
                usvt_msg_Calibration& out);
Calibration from_message(const usvt_msg_Calibration& msg);

// --- synced frame ---------------------------------------------------------------------------------------
struct SyncedFrameMessage {
  usvt_msg_SyncedFrame msg{};
  std::vector<usvt_msg_RadarPoint> points;
};
void to_message(const SyncedFrame& frame, std::uint64_t camera_seq, std::uint64_t calibration_revision,
                const Stamping& stamping, SyncedFrameMessage& out);
SyncedFrame from_message(const usvt_msg_SyncedFrame& msg);
EgoPose from_message(const usvt_msg_EgoPose& msg);

// --- detections -----------------------------------------------------------------------------------------
struct DetectionsMessage {
  usvt_msg_Detections2D msg{};
  std::vector<usvt_msg_Detection2D> detections;
};
void to_message(const FrameDetections& dets, const std::string& backend, const Stamping& stamping,
                DetectionsMessage& out);
FrameDetections from_message(const usvt_msg_Detections2D& msg);

// --- clusters -------------------------------------------------------------------------------------------
struct ClustersMessage {
  usvt_msg_RadarClusters msg{};
  std::vector<usvt_msg_RadarCluster> clusters;
};
void to_message(const FrameClusters& clusters, const Stamping& stamping, ClustersMessage& out);
FrameClusters from_message(const usvt_msg_RadarClusters& msg);

// --- tracks ---------------------------------------------------------------------------------------------
struct TrackListMessage {
  usvt_msg_TrackList msg{};
  std::vector<usvt_msg_Track> tracks;
};
void to_message(const std::vector<TrackOutput>& tracks, const std::string& sequence, std::uint32_t frame,
                std::int64_t stamp_ns, const std::string& tracker, bool rcm, bool camera_only,
                const Stamping& stamping, TrackListMessage& out);
std::vector<TrackOutput> from_message(const usvt_msg_TrackList& msg);

}  // namespace usvt::dds
