# usvt-sim preset
name: river_radar_misaligned
world: {waterway: wide_river, time_of_day: day, weather: overcast}
radar: {calibration_error_deg: [1.5, 0.6, 0.3], calibration_error_m: [0.3, 0.2, 0.1]}
targets: {ships: 2, boats: 3, vessels: 2}
