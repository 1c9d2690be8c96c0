# usvt-sim preset
name: moat_day_fog
world: {waterway: moat, time_of_day: day, weather: fog, fog_visibility_m: 120}
targets: {ships: 1, boats: 3, vessels: 1, max_range_m: 170}
