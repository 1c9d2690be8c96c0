# usvt-sim preset
name: dock_crossings
world: {waterway: dock, time_of_day: day, weather: overcast}
targets: {ships: 2, boats: 5, vessels: 2, moored: 2, max_range_m: 160}
