# usvt-ingest live from ROS 2 drivers on the same DDS domain (docs/ros2.md describes every key).
#   usvt-ingest --config deploy/config/ingest-ros2.yaml --domain 0
# Topics are ROS 2 names ("/radar/points" is the DDS topic "rt/radar/points"). A sensor has one source: a
# ROS 2 topic here or a device/UDP port under ingest.live.<sensor> (deploy/config/ingest-live.yaml), not both.
ingest:
  mode: live

  live:
    ros2:
      camera:
        enabled: true
        topic: /camera/image_raw/compressed
        type: compressed         # compressed (sensor_msgs/CompressedImage, JPEG) | image (sensor_msgs/Image)
        qos: sensor_data         # sensor_data (best effort, keep last 5) | reliable (keep last 10)
        encoding: jpeg           # what usvt/camera/image carries: jpeg | bgr8
        jpeg_quality: 90         # when a raw image is encoded to JPEG
        use_sensor_time: true    # header.stamp when it is not zero ...
        latency_ms: 35           # ... else receive time minus this [ms]
      radar:
        enabled: true
        topic: /radar/points     # sensor_msgs/PointCloud2
        qos: sensor_data
        fields:                  # RadarPoint member: PointCloud2 field name ("" or absent: not mapped)
          x_m: x
          y_m: y
          z_m: z
          doppler_mps: velocity  # radial velocity, positive away from the radar
          power_db: rcs
          # range_m, azimuth_deg, elevation_deg, comp_velocity_mps, comp_height_m: when the driver has them
        angle_unit: deg          # of mapped azimuth/elevation fields: deg | rad
        derive_polar: true       # range/azimuth/elevation from x, y, z when not mapped
        use_sensor_time: true
        latency_ms: 10
      gps:
        enabled: true
        topic: /gps/fix          # sensor_msgs/NavSatFix
        qos: sensor_data
        latency_ms: 50
      imu:
        enabled: true
        topic: /imu/data         # sensor_msgs/Imu
        qos: sensor_data
        latency_ms: 2
