# usvt-sim preset
name: lake_day_glare
world: {waterway: lake, time_of_day: day, weather: clear, glare: true}
ego: {roll_amplitude_deg: 2.0, pitch_amplitude_deg: 1.5}
targets: {ships: 2, boats: 3, vessels: 2}
