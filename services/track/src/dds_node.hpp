#pragma once

namespace usvt::track {
// The DDS process mode of usvt-track: detections and radar clusters in, joined per camera frame; tracks out.
int run_dds_node(int argc, char** argv);
}  // namespace usvt::track
