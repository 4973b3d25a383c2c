# yaml-language-server: $schema=../docs/schema/mission.schema.json
# Table service (docs/serving.md#table-service): orders come in from the tables (40 an hour
# in the ballroom, ballroom_tables.yaml); the robot waits at the bar for them, takes every
# waiting order that fits on its tray (oldest first), has the bar staff fill the glasses
# (6 s a glass), takes them to the tables in the order that gets them there soonest, the
# longest-waiting weighing more (weigh_waits), hands over (3 s a glass), comes back. The
# e-stop guard holds the robot and resumes the trip once the way has been clear for 1 s; held
# 5 s, the leg fails and deliver plans it again round the people it sees.
# The black speaker is a keep-out box in the odometry frame (origin at the start).
mission: tables
description: wait at the bar for orders, load their drinks, deliver them table by table, come back
duration: 600
limits: {speed: 0.3, accel: 0.5, jerk: 2.0, emergency: {accel: 1.0, jerk: 5.0}}  # docs/serving.md#the-legs-speed
robot: esther_tray  # a tray of 6 glasses
world: ballroom_tables
tree:
  repeat:
    child:
      selector:
        - estop_guard:
            range: 0.3
            mode: resume
            clear_for: 1 s
            hold_timeout: 5 s  # then the held leg fails and is planned again round them
            keep_out: [[[5.35, -8.55], [5.85, -8.05]]]  # the speaker
        - force_success:  # a trip that failed (a table out of reach): back to the bar
            child:
              sequence:
                - navigate: {to: bar, short_wait: 2 s}  # stopped short: round after 2 s
                - next_orders: {wait_for: 60 s}
                - load: {seconds_per_glass: 6 s}
                - deliver: {seconds_per_glass: 3 s, short_wait: 2 s}
