# expect: 6:9: 'jerk' must be > 0 m/s^3, got 0 m/s^3
mission: no jerk
limits:
  speed: 0.1
  accel: 0.1
  jerk: 0
tree: dock
