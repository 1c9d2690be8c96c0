#pragma once

namespace usvt::cluster {
// The DDS process mode of usvt-cluster (subscribes usvt/sync/frame, publishes usvt/cluster/clusters).
int run_dds_node(int argc, char** argv);
}  // namespace usvt::cluster
