# usvt-sim preset
name: canal_bridge_rain
world: {waterway: canal, time_of_day: day, weather: rain, lens_droplets: 6,
        bridge_distances_m: [45, 140], bridge_deck_height_m: 4.5, bridge_spans: 3}
ego: {speed_mps: 1.5}
targets: {ships: 1, boats: 3, vessels: 1, max_range_m: 160}
