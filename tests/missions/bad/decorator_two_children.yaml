# expect: 4:11: 'invert' takes exactly one child, got 2; wrap them in a sequence
mission: crowded
tree:
  invert: [dock, serve]
