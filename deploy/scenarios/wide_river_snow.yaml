# usvt-sim preset
name: wide_river_snow
world: {waterway: wide_river, time_of_day: day, weather: snow, lens_droplets: 3}
targets: {ships: 2, boats: 2, vessels: 2}
