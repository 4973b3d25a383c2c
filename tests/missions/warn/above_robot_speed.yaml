# expect: 3:17: limits.speed 0.6 m/s is above the robot's max speed 0.5 m/s (esther)
mission: faster than the robot
limits: {speed: 0.6, accel: 1, jerk: 5}
tree:
  sequence: [accelerate: {direction: 3}, decelerate]
