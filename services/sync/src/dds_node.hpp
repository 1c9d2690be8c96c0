#pragma once

namespace usvt::sync {
// The DDS process mode of usvt-sync: camera, radar, GPS, IMU in; synced frames and the latched calibration
// out.
int run_dds_node(int argc, char** argv);
}  // namespace usvt::sync
