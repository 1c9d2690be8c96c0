# One DBSCAN cluster of radar points (usvt/cluster/clusters, usvt::msg::RadarCluster). Radar frame: x forward,
# y left, z up.
int32 id                      # label within this frame, 0-based
float64 centroid_x_m
float64 centroid_y_m
float64 centroid_z_m
float64 range_m
float64 azimuth_deg
uint32 point_count
float64 mean_power_db
float64 max_power_db
float64 radial_velocity_mps   # mean ego-compensated radial velocity
bool velocity_valid           # the 2D velocity fit is well conditioned
float64 velocity_x_mps
float64 velocity_y_mps
float64 direction_deg         # heading of the 2D velocity, atan2(vy, vx)
float64 extent_length_m       # oriented box in the horizontal plane
float64 extent_width_m
float64 extent_yaw_deg
bool image_box_valid          # at least one point projects into the image
float64 image_left_px         # box of the projected points [px]
float64 image_top_px
float64 image_width_px
float64 image_height_px
int16 class_hint              # class guess from size/power/speed, -1: none
