#include "usvt/record/compiled_types.hpp"

#include "usvt/dds/types.hpp"

namespace usvt::record {

const dds_topic_descriptor_t* compiled_usvt_type(const std::string& type_name) {
  static const dds_topic_descriptor_t* const descriptors[] = {
      &usvt_msg_CameraImage_desc,     &usvt_msg_RadarScan_desc,     &usvt_msg_GpsFix_desc,
      &usvt_msg_ImuSample_desc,       &usvt_msg_Calibration_desc,   &usvt_msg_SyncedFrame_desc,
      &usvt_msg_Detections2D_desc,    &usvt_msg_RadarClusters_desc, &usvt_msg_TrackList_desc,
      &usvt_msg_TrackerSnapshot_desc, &usvt_msg_StageHealth_desc,   &usvt_msg_EndOfSequence_desc,
      &usvt_msg_ReplayControl_desc,   &usvt_msg_SequenceInfo_desc};
  for (const auto* d : descriptors) {
    if (type_name == d->m_typename) return d;
  }
  return nullptr;
}

}  // namespace usvt::record
