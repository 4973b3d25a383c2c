# expect: 3:10: YAML merge keys (<<) are not allowed
mission: merge
limits: {<<: {speed: 0.1}, accel: 0.1}
tree: dock
