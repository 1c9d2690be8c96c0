# usvt-sim preset
name: lake_encounters_overcast
world: {waterway: lake, time_of_day: day, weather: overcast}
targets: {ships: 1, boats: 1, vessels: 1, encounters: 3, encounter_near_m: [40, 100]}
