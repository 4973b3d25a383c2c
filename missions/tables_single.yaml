# yaml-language-server: $schema=../docs/schema/mission.schema.json
# tables.yaml with one table per trip (next_orders max_tables: 1): the robot takes the oldest
# waiting order and any other for the same table that fits, delivers, comes back. For
# comparison with the multi-stop trips of tables.yaml (docs/benchmarks.md).
mission: tables single
description: table service, one table per trip (to compare with tables.yaml)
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
                - next_orders: {wait_for: 60 s, max_tables: 1}
                - load: {seconds_per_glass: 6 s}
                - deliver: {seconds_per_glass: 3 s, short_wait: 2 s}
