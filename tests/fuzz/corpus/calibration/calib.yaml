image_width: 1920
image_height: 1080
camera_matrix: [1000, 0, 960, 0, 1000, 540, 0, 0, 1]
distortion: [-0.1, 0.01, 0.001, -0.002, 0]
radar_to_camera: [0, -1, 0, 0.1, 0, 0, -1, 0.5, 1, 0, 0, -0.2, 0, 0, 0, 1]
radar_time_offset_ns: -1500000
