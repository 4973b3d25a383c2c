# expect: 3:17: 'speed' must be > 0 m/s, got -0.1 m/s
mission: backwards
limits: {speed: -0.1}
tree: dock
