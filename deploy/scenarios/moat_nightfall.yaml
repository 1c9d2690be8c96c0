# usvt-sim preset
name: moat_nightfall
world: {waterway: moat, time_of_day: nightfall, weather: clear, bridge_distances_m: [90]}
targets: {ships: 1, boats: 3, vessels: 1, max_range_m: 170}
