#pragma once

namespace usvt::detect {
// The DDS process mode of usvt-detect: camera images in, one detection list per camera frame out.
int run_dds_node(int argc, char** argv);
}  // namespace usvt::detect
