# expect: 7:32: 'range' is time (s) but must be length (m)
mission: units
tree:
  repeat:
    child:
      selector:
        - estop_guard: {range: 3 s}
        - dock
