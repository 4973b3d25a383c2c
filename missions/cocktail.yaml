# yaml-language-server: $schema=../docs/schema/mission.schema.json
# The cocktail-hour roam (report sections 3.5-3.9): pick a free direction at random, ramp up
# to 0.1 m/s, cruise until a guest, table or wall is 0.8 m ahead (or a goal point is within
# 0.2 m), dock with a smooth stop, serve for 10 s, and start again -- for the whole duration.
# The e-stop guard is checked on every tick: anything the IR sees within 0.3 m of the path
# the robot's disc sweeps stops it at the emergency limits, and the roam starts over with a
# new direction. The ballroom's black speaker (world [11.35, 0.15]-[11.85, 0.65]) is
# invisible to the IR, so it is marked as a keep-out box in the odometry frame, whose origin
# is the robot's start (world [6.0, 0.7]).
mission: cocktail
description: roam the ballroom serving drinks, docking at guests and tables
duration: 600
limits: {speed: 0.1, accel: 0.1, jerk: 0.1, emergency: {accel: 1.0, jerk: 5.0}}
world: ballroom  # a shipped world, by name (waiterbt/data/worlds/)
tree:
  repeat:
    child:
      selector:
        - estop_guard:
            range: 0.3
            keep_out: [[[5.35, -0.55], [5.85, -0.05]]]  # the speaker
        - sequence:
            - random_direction: {samples: 3, clear_range: 0.8, hemmed_in: clearest}
            - accelerate
            - cruise: {dock_range: 0.8, dock_radius: 0.2}
            - dock
            - serve: {seconds: 10}
