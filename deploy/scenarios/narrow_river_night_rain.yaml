# usvt-sim preset
name: narrow_river_night_rain
world: {waterway: narrow_river, time_of_day: night, weather: rain, lens_droplets: 8}
targets: {ships: 1, boats: 3, vessels: 1, max_range_m: 150, lit_fraction_at_night: 0.5}
