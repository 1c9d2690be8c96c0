# usvt-sim preset
name: dock_night
world: {waterway: dock, time_of_day: night, weather: clear}
ego: {speed_mps: 0.8}
targets: {ships: 3, boats: 2, vessels: 1, moored: 3, lit_fraction_at_night: 0.6}
