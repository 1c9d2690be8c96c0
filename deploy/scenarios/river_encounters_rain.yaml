# usvt-sim preset
name: river_encounters_rain
world: {waterway: wide_river, time_of_day: day, weather: rain, lens_droplets: 4}
targets: {ships: 1, boats: 1, vessels: 1, encounters: 3, encounter_gap_m: [10, 40]}
