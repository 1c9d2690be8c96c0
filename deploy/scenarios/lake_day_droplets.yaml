# usvt-sim preset
name: lake_day_droplets
world: {waterway: lake, time_of_day: day, weather: rain, lens_droplets: 12}
ego: {roll_amplitude_deg: 2.5, pitch_amplitude_deg: 2.0}
targets: {ships: 2, boats: 3, vessels: 2}
