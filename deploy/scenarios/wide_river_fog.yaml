# usvt-sim preset
name: wide_river_fog
world: {waterway: wide_river, time_of_day: day, weather: fog, fog_visibility_m: 150}
targets: {ships: 3, boats: 2, vessels: 1}
