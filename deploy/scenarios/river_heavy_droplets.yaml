# usvt-sim preset
name: river_heavy_droplets
world: {waterway: wide_river, time_of_day: day, weather: rain, lens_droplets: 5,
        droplet_radius_frac: [0.04, 0.1], droplet_life_s: [1, 5]}
targets: {ships: 2, boats: 3, vessels: 2}
detections: {droplet_occlusion: 0.9}
