# usvt-ingest on the boat: live sensors (docs/ingest.md describes every key).
#   usvt-ingest --config deploy/config/ingest-live.yaml
# Command-line overrides: --camera-source, --radar-port, --imu-port, --gps-port, --gps-device, --gps-baud.
ingest:
  mode: live

  live:
    camera:
      enabled: true
      # The Xavier's CSI camera through GStreamer; a V4L2 device ("0", /dev/video0), an rtsp:// URL (the 360°
      # network camera) or a video file (paced at fps) work the same way.
      source: "nvarguscamerasrc ! video/x-raw(memory:NVMM),width=1920,height=1080,framerate=30/1 ! nvvidconv ! video/x-raw,format=BGRx ! videoconvert ! video/x-raw,format=BGR ! appsink drop=true max-buffers=1"
      width_px: 1920
      height_px: 1080
      fps: 30
      encoding: jpeg           # jpeg | bgr8
      jpeg_quality: 90
      latency_ms: 35           # capture-to-receive latency subtracted from the receive time [ms]
      reopen_initial_s: 0.5
      reopen_max_s: 10.0
    radar:                     # usvt radar datagrams from the radar's driver bridge
      enabled: true
      bind_address: 0.0.0.0
      port: 5601
      use_sensor_time: true    # the datagram's stamp_ns when non-zero
      latency_ms: 10           # else receive time minus this [ms]
      offset_window: 101
      max_pending_scans: 4
    imu:
      enabled: true
      bind_address: 0.0.0.0
      port: 5602
      use_sensor_time: true
      latency_ms: 2
      offset_window: 101
    gps:
      enabled: true
      transport: serial        # serial | udp
      device: /dev/ttyUSB0
      baud: 115200
      bind_address: 0.0.0.0
      port: 5603
      sentences: [GGA, RMC, VTG]
      use_sensor_time: true    # NMEA UTC time of the fix
      latency_ms: 50
      offset_window: 101
      reopen_initial_s: 0.5
      reopen_max_s: 10.0
