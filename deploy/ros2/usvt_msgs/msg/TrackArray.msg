# The tracks of one camera frame (usvt/track/tracks). header.stamp: the frame's sensor time; frame_id: the
# camera frame (usvt-ros2-bridge --camera-frame).
std_msgs/Header header
string sequence_name          # dataset sequence, or "live"
uint32 frame                  # camera frame index, 1-based
string tracker                # bytetrack, ocsort, botsort, hybridsort
bool rcm                      # radar-camera matching on
bool camera_only              # radar clusters did not arrive in time for this frame
Track[] tracks
