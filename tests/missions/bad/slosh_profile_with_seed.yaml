# expect: 4:31: 'profile: slosh' shapes the optimal profile's S-curve
mission: slosh with seed
profile: seed
limits: {speed: 0.1, profile: slosh}
tree: dock
