# usvt-sim preset
name: calibration_drive
duration_s: 60
world: {waterway: narrow_river, time_of_day: day, weather: clear}
ego: {speed_mps: 1.0}
targets: {ships: 1, boats: 3, vessels: 1, moored: 4, max_range_m: 100}
