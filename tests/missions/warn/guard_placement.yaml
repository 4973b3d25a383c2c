# expect: 5:7: 'Estop Guard' is not the first child of a (reactive) selector
mission: misplaced guard
tree:
  sequence:
    - estop_guard
    - dock
