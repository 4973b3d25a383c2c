# expect: 7:32: e-stop range 0.9 m is not below the dock range 0.8 m of 'Cruise' (line 10)
mission: estop before dock
tree:
  repeat:
    child:
      selector:
        - estop_guard: {range: 0.9}
        - sequence:
            - random_direction
            - cruise: {dock_range: 0.8}
