# usvt-sim preset
name: river_crossings
world: {waterway: wide_river, time_of_day: day, weather: clear}
targets: {ships: 1, boats: 6, vessels: 3, max_range_m: 160}
