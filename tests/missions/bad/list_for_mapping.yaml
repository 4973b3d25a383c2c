# expect: 3:9: 'limits' takes a mapping of parameters, not a list
mission: shapes
limits: [0.1, 0.1, 0.1]
tree: dock
