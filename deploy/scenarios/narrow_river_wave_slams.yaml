# usvt-sim preset
name: narrow_river_wave_slams
world: {waterway: narrow_river, time_of_day: day, weather: overcast}
ego: {speed_mps: 1.0, jolts_per_minute: 10, jolt_amplitude_deg: 2.5}
targets: {ships: 1, boats: 3, vessels: 1, max_range_m: 150}
