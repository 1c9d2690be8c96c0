# One usvt track in one camera frame (usvt/track/tracks, usvt::msg::Track).

uint8 STATE_TENTATIVE = 0
uint8 STATE_TRACKED = 1
uint8 STATE_LOST = 2
uint8 STATE_REMOVED = 3

uint64 id                     # never reused, also across tracker restarts
int16 class_id                # 0 ship, 1 boat, 2 vessel, 3 unknown
string class_name             # ship, boat, vessel, unknown
float64 score                 # detection score of the last matched detection, 0..1

# Box in image pixels: left/top corner and size.
float64 left_px
float64 top_px
float64 width_px
float64 height_px
float64 velocity_u_pxps       # box-centre velocity in the image [px/s]
float64 velocity_v_pxps

uint8 state                   # STATE_*
bool radar_supported          # matched to radar evidence in this frame
float64 radar_velocity_x_mps  # velocity of the associated radar cluster, radar frame [m/s]
float64 radar_velocity_y_mps
uint32 age_frames
uint32 hits

# Last radar cluster of the track (fusion mode), radar frame: x forward, y left.
bool radar_position_valid
float64 range_m
float64 bearing_deg           # counter-clockwise from the radar's x axis
float64 radar_x_m
float64 radar_y_m

# On the water: local ENU frame anchored at the first GPS fix (fusion mode with GPS/IMU).
bool world_valid
float64 east_m
float64 north_m
float64 velocity_east_mps
float64 velocity_north_mps
float64 speed_mps             # over ground
float64 course_deg            # over ground, clockwise from north, 0..360
bool geodetic_valid
float64 latitude_deg          # WGS-84
float64 longitude_deg
