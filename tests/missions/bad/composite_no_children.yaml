# expect: 4:13: 'sequence' has no children
mission: lonely
tree:
  sequence: []
