# usvt-track configuration (loaded with `usvt-track --config deploy/config/track.yaml`, and by the tracker
# process). Every key below `track.` except `tracker` is optional: the preset gives the defaults and any key
# given here overrides it. Unknown keys are errors.
track:
  tracker: bytetrack          # bytetrack | ocsort | botsort | hybridsort
  preset: usvtrack            # usvtrack (paper thresholds) | reference (each tracker's own defaults)
  per_class: true             # one tracker per class, classes never mixed
  max_lost_tracks: 10000      # memory bounds: lost tracks (ByteTrack family), tracks (SORT family),
  max_tracks: 10000           # per-class sub-trackers; large enough never to change a normal output
  max_classes: 64
  time_base: seconds          # seconds: clock from sensor stamps, lifetimes *_s | frames: reference counting

  bytetrack:
    high_thresh: 0.5          # first association: score > high
    low_thresh: 0.1           # second association: low < score < high
    new_track_thresh: 0.2     # new track: score >= this
    track_buffer_frames: 100  # time_base frames: lost tracks kept int(frame_rate / 30 * buffer) frames
    track_buffer_s: 3.333     # time_base seconds: lost tracks kept this long
    frame_rate_hz: 30.0
    match_thresh: 0.8         # first-stage cost limit (1 - IoU * score)
    second_match_thresh: 0.5  # second-stage IoU distance limit (when RCM is off)
    unconfirmed_match_thresh: 0.7
    duplicate_iou_distance: 0.15
    fuse_score: true

  botsort:
    camera_motion_compensation: true   # needs GlobalMotion per frame

  cmc:                        # which camera motion BoT-SORT compensates (docs/field-robustness.md)
    mode: image               # off | image (detector's estimate) | imu (body rates, else attitude change) | image_then_imu
    radar_yaw_in_body_deg: 0.0  # keep equal to sync.radar.yaw_in_body_deg (IMU modes)
    max_rotation_deg: 10.0    # a larger attitude change between frames is an IMU glitch: not used, counted

  ocsort:
    det_thresh: 0.5
    max_age_frames: 100       # time_base frames
    max_age_s: 3.333          # time_base seconds
    use_byte: true            # the BYTE stage is the one RCM replaces

  rcm:
    enabled: false            # --rcm on the command line
    theta_rcm: 0.5            # gate on 1 - exp(-lambda * D_radar)
    theta_iou: 0.5            # gate on the IoU distance
    alpha: 0.7                # weight of the radar term
    lambda: 1.2
    missing_radar_distance: 0.5   # normalised radar distance when a side has no radar evidence
    assignment_thresh: 0.5        # RCM pairs costing more are never matched
    min_point_count: 1
    velocity_process_noise_mps: 0.5
    min_velocity_std_mps: 0.27    # radar velocity resolution
    radar_state_max_age_frames: 15  # time_base frames
    radar_state_max_age_s: 0.5      # time_base seconds
    radial_evidence: true         # ill-conditioned 2-D fits still give their radial velocity (1 dof)
    radial_init_std_mps: 3.0      # tangential std of a radar state started from radial evidence
    radar_gate_probability: 0.99  # D_radar scaled so theta_rcm sits at this chi quantile (0: unscaled)
    stage1_radar_gate: false      # beyond the paper
    stage1_gate: 0.9
    radar_keepalive: false        # beyond the paper
    keepalive_max_frames: 30
    keepalive_min_iou: 0.1

  fusion:                     # radar-camera fusion beyond the paper (docs/fusion.md); --rcm fusion turns it on
    enabled: false
    range_gate: false         # stage 1: no pair whose detection's cluster lies at another range (measured, not kept)
    relaxed: true             # unmatched tracks re-find their detection through their cluster (sway)
    coast: true               # unmatched tracks coast on their cluster, boxes output (droplets, occlusion)
    radar_births: false       # low detections backed by an unclaimed cluster start tracks (measured, not kept)
    radar_birth_min_score: 0.2
    coast_max_s: 2.0          # at most this long since the camera last saw the track
    coast_hidden_max_s: 5.0   # then kept on its cluster without output up to this long: the id survives (train splits)
    radar_gap_s: 0.1          # coasting tracks held on their prediction between radar scans
    image_gate: 0.5           # cluster within the predicted box grown by this x its size ...
    image_gate_pad_px: 24.0   # ... plus this
    range_gate_m: 4.0         # |range - predicted| <= range_gate_m + range_gate_frac x range + rate x dt
    range_gate_frac: 0.08
    range_gate_rate_mps: 2.0
    relaxed_max_size_ratio: 1.6
    relaxed_offset_gate: 0.0    # relaxed pairs: detection centre vs cluster + the track's offset, x box size (0: off)
    relaxed_shared_s: 0.5     # no relaxed pair this long after the track's cluster explained 2 detections (0: off; train)
    shared_hold: true         # and coasts on it held on the prediction for as long (train splits)
    offset_smoothing: 0.3
    min_point_count: 2
    accel_noise_mps2: 0.5     # world-frame state: constant-velocity filter on the track's cluster centroids
    centroid_noise_m: 1.5     # centroid noise per axis: max(centroid_noise_m, centroid_noise_frac x range)
    centroid_noise_frac: 0.03
    centroid_bias_m: 2.0      # stated position_std_m adds max(centroid_bias_m, centroid_bias_frac x range)
    centroid_bias_frac: 0.035
    position_gate_chi2: 9.21  # a cluster beyond this squared Mahalanobis distance is an outlier (chi2 2 dof, 99 %)
    position_reset_misses: 3  # outliers in a row that restart the filter
    position_gate: true       # coast only on clusters inside the gate (chosen on train splits)
    coast_min_updates: 2      # coast / relax only once the track's filter has taken this many clusters (it gates then)
    detections_first: true    # clusters behind left-over detections are matched first (chosen on train splits)
    refind_min_iou: 0.1       # a coasting track re-finds a left-over detection at this IoU (0: off; train splits)
    coast_hold_iou: 0.2       # a coast box overlapping the prediction below this IoU is not applied: held (0: off; train)
    revive_max_s: 10.0        # a lost track a new detection's cluster lies in the world gate of is revived (0: off; train)
    revive_gate_chi2: 9.21    # that gate (squared Mahalanobis, 2 dof); with the ego pose only
    height_gate_m: 0.0        # no coasting/revival on a cluster this far (or frac x range) off the track's height (measured, not kept)
    height_gate_frac: 0.03
