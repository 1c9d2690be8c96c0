# usvt-sim preset
name: canal_heavy_droplets
world: {waterway: canal, time_of_day: day, weather: overcast, lens_droplets: 4,
        droplet_radius_frac: [0.04, 0.1], droplet_life_s: [1, 5]}
targets: {ships: 1, boats: 3, vessels: 1, max_range_m: 160}
detections: {droplet_occlusion: 0.9}
