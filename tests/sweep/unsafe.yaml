# Deliberately unsafe: the cocktail roam at 0.3 m/s with an e-stop range of 0.1 m and
# gentle limits, in a crowded randomised room: it cannot always stop in time, so some
# evenings (seeds) end in a collision or a spill and others do not.
mission: unsafe
duration: 30
limits: {speed: 0.3, accel: 0.1, jerk: 0.1, emergency: {accel: 0.3, jerk: 1.0}}
world: crowded.yaml
tree:
  repeat:
    child:
      selector:
        - estop_guard: {range: 0.1}
        - sequence:
            - random_direction: {samples: 3, clear_range: 0.8}
            - accelerate
            - cruise: {dock_range: 0.8, dock_radius: 0.2}
            - dock
            - serve: {seconds: 2}
