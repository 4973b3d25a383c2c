# expect: 5:7: 'move' needs one of 'by' or 'to'
mission: nowhere
tree:
  sequence:
    - move: {speed: 0.1}
