# usvt-sim preset
name: dock_encounters_fog
world: {waterway: dock, time_of_day: day, weather: fog, fog_visibility_m: 150}
targets: {ships: 1, boats: 1, vessels: 0, moored: 2, encounters: 3, encounter_near_m: [25, 60]}
