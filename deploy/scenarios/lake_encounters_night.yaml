# usvt-sim preset
name: lake_encounters_night
world: {waterway: lake, time_of_day: night, weather: clear}
targets: {ships: 1, boats: 1, vessels: 1, lit_fraction_at_night: 0.7, encounters: 3}
