# The cocktail-hour roam (report sections 3.5-3.9): pick a free direction at random, ramp up
# to 0.1 m/s, cruise until a guest, table or wall is 0.8 m ahead (or a goal point is within
# 0.2 m), dock with a smooth stop, serve for 10 s, and start again -- for the whole duration.
# The e-stop guard is checked on every tick: closer than 0.3 m in the direction of motion,
# the robot stops at the emergency limits and the roam starts over with a new direction.
mission: cocktail
description: roam the ballroom serving drinks, docking at guests and tables
duration: 600
limits: {speed: 0.1, accel: 0.1, jerk: 0.1, emergency: {accel: 1.0, jerk: 5.0}}
world: worlds/ballroom.yaml
tree:
  repeat:
    child:
      selector:
        - estop_guard: {range: 0.3}
        - sequence:
            - random_direction: {samples: 3, clear_range: 0.8}
            - accelerate
            - cruise: {dock_range: 0.8, dock_radius: 0.2}
            - dock
            - serve: {seconds: 10}
