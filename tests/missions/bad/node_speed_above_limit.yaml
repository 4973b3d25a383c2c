# expect: 6:27: speed 0.3 m/s of 'Accelerate' is above limits.speed 0.1 m/s
mission: too fast
limits: {speed: 0.1}
tree:
  sequence:
    - accelerate: {speed: 0.3, direction: 3}
    - decelerate
