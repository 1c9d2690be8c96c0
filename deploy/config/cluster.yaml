# usvt-cluster: radar DBSCAN clustering (docs/cluster.md explains every key and how the defaults were chosen).
cluster:
  dbscan:
    eps: 3.0            # neighbourhood radius in the weighted feature space (required, > 0)
    min_points: 5       # neighbourhood size that makes a point core, the point itself included (required, >= 1)
  features:
    weight_x: 1.0       # DBSCAN coordinate = weight * value
    weight_y: 1.0
    weight_z: 0.5       # radar height is noisy
    velocity: none      # none, comp (ego-compensated radial velocity) or doppler
    weight_velocity: 0.5  # [m per m/s], used when velocity is not none
  filter:
    min_range_m: 0.5
    max_range_m: 200.0
    min_azimuth_deg: -55.0   # radar HFOV 110 deg
    max_azimuth_deg: 55.0
    min_elevation_deg: -22.5 # radar VFOV 45 deg
    max_elevation_deg: 22.5
    min_power_db: -1000.0    # off
    fov_warn_fraction: 0.2       # warn (once per sequence) when the azimuth/elevation gates drop more than this
    fov_warn_window_points: 100  # share of a window of at least this many points (health: fov_warnings)
    outlier:
      enabled: false         # PCL StatisticalOutlierRemoval for water clutter
      mean_k: 8
      stddev_mul: 1.0
  cluster_features:
    velocity:
      min_points: 3
      min_azimuth_spread_deg: 2.0
      max_condition: 2000.0
    image_box:
      expand_top: 0.5        # fraction of the projected points' box height added above
      expand_bottom: 0.1
      min_height_px: 4.0
    class_hint:
      min_points: 3
      boat_max_length_m: 8.0
      boat_max_mean_power_db: 13.0
      vessel_min_speed_mps: 1.8
