# usvt-sync: pairs every camera frame with a radar scan, gives it the ego pose and projects the radar points.
# Durations in ms. docs/sync.md explains every key.
sync:
  calibration:                    # read by the process, not by the library
    file: calib/calibration.yaml  # YAML form, or a WaterScenes .txt (then image_width/height below are used)
    image_width: 1920
    image_height: 1080
  pairing:
    radar_period_ms: 66.667       # 15 Hz radar
    tolerance_ms: 33.333          # half a radar period
    time_offset_source: calibration  # calibration: Calibration.radar_time_offset_ns; config: the key below
    radar_time_offset_ms: 0.0     # added to radar stamps to put them on the camera clock
    live_max_wait_ms: 500         # live mode: longest hold of a frame for a late scan
    live_wait_for_pose: false     # live mode: also hold frames until GPS and IMU bracket them
    live_pairing: causal          # live mode: nearest (wait for a possibly nearer scan) | causal (no wait)
    jump_threshold_ms: 1000       # a stamp step larger than this is a jump (counted; backward = new epoch)
  pose:
    max_extrapolation_ms: 500
    max_interpolation_gap_ms: 1000
    velocity_source: gps_speed    # gps_speed | gps_position | imu
    gps_velocity_window_ms: 1000  # gps_position only
  radar:
    compensate_doppler: true      # fill comp_velocity when a point lacks it
    yaw_in_body_deg: 0.0          # radar x axis relative to the hull's forward axis, counter-clockwise
    project_points: true
  buffers:
    max_pending_frames: 300
    max_radar_scans: 64
    max_pose_samples: 4000
