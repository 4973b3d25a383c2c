# expect: 4:19: 'count' must be >= 1, got 0
mission: never
tree:
  repeat: {count: 0, child: dock}
