# The worked example of docs/missions.md section 4 (without its world file).
mission: two tables
limits: {speed: 0.15, accel: 0.3, jerk: 1.0}
define:
  table:
    params:
      at: {type: vec2, unit: m, doc: where the table is}
      wait: {unit: s, default: 20}
    tree:
      sequence:
        name: table at $at
        children:
          - move: {to: $at}
          - serve: {seconds: $wait}
tree:
  selector:
    - estop_guard: {range: 0.3, mode: resume, clear_for: 2 s}
    - sequence:
        - table: {at: [3.0, 1.5]}
        - table: {at: [5.0, -1.0], wait: 30 s}
        - move: {to: [0, 0]}
