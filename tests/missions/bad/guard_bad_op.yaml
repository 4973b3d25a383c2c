# expect: 4:39: operator '<' needs a number, not 'many'
mission: guard
tree:
  guard: {key: docks, op: "<", value: many, child: dock}
