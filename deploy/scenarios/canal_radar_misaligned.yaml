# usvt-sim preset
name: canal_radar_misaligned
world: {waterway: canal, time_of_day: day, weather: clear}
radar: {calibration_error_deg: [-2.0, -0.7, 0.4], calibration_error_m: [-0.2, 0.3, -0.1]}
targets: {ships: 1, boats: 3, vessels: 1, max_range_m: 160}
