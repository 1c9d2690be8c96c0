# usvt-ingest: dataset replay or live sensors (docs/ingest.md describes every key).
ingest:
  mode: replay                 # replay | live

  replay:
    dataset_root: ""           # dataset root (images/, radar/, gps/, imu/); --dataset overrides
    sequence: ""               # sequence name; --seq overrides
    pacing: realtime           # realtime (paced by stamps / rate) | lockstep (back-pressure sets the pace)
    rate: 1.0                  # realtime speed factor (> 0)
    start_offset_s: 0.0        # skip this much from the first stamp [s]
    duration_s: 0.0            # replay this much [s]; 0: to the end
    loop: false                # repeat; stamps keep increasing by the sequence period each pass (also lockstep)
    read_ahead: 8              # samples read ahead on the reader thread
    verify_jpeg: true          # SOI/EOI/SOF check; failing frames are counted and skipped
    progress_interval_s: 1.0   # progress line on the terminal; 0: off
    streams: {camera: true, radar: true, gps: true, imu: true}
    flow:                      # lockstep only: flow control against the tracker's output (docs/ingest.md)
      window_frames: 8         # camera frames in flight beyond the last one tracked; 0: off (DDS back-pressure only)
      credit_timeout_s: 5.0    # no credit this long: write on without one (logged, counted) until the next

  live:
    camera:
      enabled: false
      source: "0"              # V4L2 index or /dev/videoN, GStreamer pipeline ending in appsink, rtsp:// URL, file
      width_px: 1920           # requested from V4L2 devices; 0: device default
      height_px: 1080
      fps: 30
      encoding: jpeg           # jpeg | bgr8
      jpeg_quality: 90
      latency_ms: 0            # capture-to-receive latency subtracted from the stamp [ms]
      reopen_initial_s: 0.5    # reopen backoff, doubling up to reopen_max_s
      reopen_max_s: 10.0
    radar:                     # usvt radar datagrams (docs/ingest.md)
      enabled: false
      bind_address: 0.0.0.0
      port: 5601
      use_sensor_time: true    # stamp with the datagram's stamp_ns when non-zero
      latency_ms: 0            # else receive time minus this [ms]
      offset_window: 101       # samples in the clock-offset running median
      max_pending_scans: 4
    imu:
      enabled: false
      bind_address: 0.0.0.0
      port: 5602
      use_sensor_time: true
      latency_ms: 0
      offset_window: 101
    gps:                       # NMEA 0183 GGA/RMC/VTG
      enabled: false
      transport: serial        # serial | udp
      device: /dev/ttyUSB0
      baud: 9600
      bind_address: 0.0.0.0    # udp
      port: 5603
      sentences: [GGA, RMC, VTG]   # what the receiver sends per epoch
      use_sensor_time: true
      latency_ms: 0
      offset_window: 101
      reopen_initial_s: 0.5
      reopen_max_s: 10.0
