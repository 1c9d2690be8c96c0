# usvt-ingest live from ROS 2 topics, as ros2_interop.sh runs it (reliable QoS: the test counts every sample).
ingest:
  mode: live
  live:
    ros2:
      camera:
        enabled: true
        topic: /camera/image_raw
        type: image
        qos: reliable
        encoding: bgr8
      radar:
        enabled: true
        topic: /radar/points
        qos: reliable
        fields:
          doppler_mps: velocity
          power_db: rcs
      gps:
        enabled: true
        topic: /gps/fix
        qos: reliable
      imu:
        enabled: true
        topic: /imu/data
        qos: reliable
