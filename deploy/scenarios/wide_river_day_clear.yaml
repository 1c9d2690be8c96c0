# usvt-sim preset
name: wide_river_day_clear
world: {waterway: wide_river, time_of_day: day, weather: clear}
targets: {ships: 3, boats: 2, vessels: 2}
