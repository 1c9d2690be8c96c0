# usvt-ingest live from a ROS 2 CompressedImage topic, as ros2_interop.sh runs it.
ingest:
  mode: live
  live:
    ros2:
      camera:
        enabled: true
        topic: /camera/image_raw/compressed
        type: compressed
        qos: reliable
        encoding: jpeg
