# The radar clusters of one camera frame (usvt/cluster/clusters). header.frame_id: the radar frame
# (usvt-ros2-bridge --radar-frame).
std_msgs/Header header
string sequence_name
uint32 frame                  # camera frame index, 1-based
bool radar_less               # the frame had no radar scan
uint32 input_points
Cluster[] clusters
