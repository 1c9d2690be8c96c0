# usvt-sim preset
name: lake_nightfall_overcast
world: {waterway: lake, time_of_day: nightfall, weather: overcast}
targets: {ships: 2, boats: 3, vessels: 2}
