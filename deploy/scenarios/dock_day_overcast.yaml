# usvt-sim preset
name: dock_day_overcast
world: {waterway: dock, time_of_day: day, weather: overcast, bridge_distances_m: [160]}
targets: {ships: 3, boats: 2, vessels: 2, moored: 3}
