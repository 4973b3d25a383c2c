# expect: 5:30: 'move' takes 'by' or 'to', not both
mission: confused
tree:
  sequence:
    - move: {by: [1, 0], to: [2, 0]}
