# expect: 4:16: 'key' must be a blackboard variable name like 'estops', not '/docks'
mission: guard
tree:
  guard: {key: /docks, value: 3, child: dock}
