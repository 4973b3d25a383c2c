# expect: 4:5: YAML syntax error: expected ',' or '}', but got ':'
mission: broken
limits: {speed: 0.1, accel: 0.1
tree: dock
