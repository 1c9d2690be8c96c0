# usvt-sim preset
name: dock_encounters_nightfall
world: {waterway: dock, time_of_day: nightfall, weather: clear}
targets: {ships: 1, boats: 1, vessels: 0, moored: 2, encounters: 3, encounter_near_m: [25, 60]}
