# Every composite and decorator, names, units, and a parameterised local subtree.
mission: every construct
description: not a useful mission -- a tour of the language
tick_hz: 50
duration: 5 min
limits:
  speed: 20 cm/s
  accel: 0.5
  jerk: 1.8
  emergency: {accel: 1.0, jerk: 5.0}
seed: 7
define:
  patrol:
    params:
      range: {unit: m, default: 0.3}
      legs: {type: count, default: 2}
      speed: {unit: m/s, default: null}
    tree:
      selector:
        - estop_guard: {range: $range, mode: resume, clear_for: 2 s}
        - repeat:
            count: $legs
            child:
              sequence: [random_direction, accelerate: {speed: $speed}, cruise, decelerate]
tree:
  sequence:
    name: Tour
    children:
      - patrol: {legs: 3, speed: 0.15}
      - patrol: {name: Slow patrol}
      - timeout:
          seconds: 30
          child:
            reactive_sequence:
              - guard: {key: docks, op: "<", value: 3, child: {cruise: {dock_range: 90 cm}}}
              - dock: {stop_at: 0.5}
      - retry: {count: 3, child: {move: {to: [0, 0]}}}
      - memory_selector:
          - invert: [dock]
          - serve: {seconds: 5}
      - parallel:
          policy: success_on_one
          children:
            - wait: {seconds: 1.5}
            - guard: {key: guests_waiting, value: true, child: serve}
      - parallel: {children: [wait: {seconds: 1}, wait: {seconds: 2}], synchronise: false}
