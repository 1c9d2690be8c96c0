# usvt-sim preset
name: river_encounters
world: {waterway: wide_river, time_of_day: day, weather: clear}
targets: {ships: 1, boats: 1, vessels: 1, encounters: 3}
