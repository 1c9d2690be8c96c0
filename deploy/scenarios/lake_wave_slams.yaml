# usvt-sim preset
name: lake_wave_slams
world: {waterway: lake, time_of_day: day, weather: clear}
ego: {roll_amplitude_deg: 2.0, pitch_amplitude_deg: 1.5, jolts_per_minute: 12, jolt_amplitude_deg: 3.0}
targets: {ships: 2, boats: 3, vessels: 2}
