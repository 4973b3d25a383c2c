# expect: 8:32: at 0.5 m/s the robot needs 0.225 m to stop (emergency limits 1 m/s², 5 m/s³, 0.1 s latency) but the e-stop range is 0.2 m
mission: fast and close
limits: {speed: 0.5, accel: 0.5, jerk: 1.8}
tree:
  repeat:
    child:
      selector:
        - estop_guard: {range: 0.2}
        - sequence: [random_direction, accelerate, cruise, dock]
