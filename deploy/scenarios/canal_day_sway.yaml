# usvt-sim preset
name: canal_day_sway
world: {waterway: canal, time_of_day: day, weather: clear, bridge_distances_m: [60],
        bridge_deck_height_m: 5.0, bridge_spans: 2}
ego: {roll_amplitude_deg: 3.5, pitch_amplitude_deg: 2.5, sway_period_s: 2.8}
targets: {ships: 1, boats: 3, vessels: 1, max_range_m: 160}
