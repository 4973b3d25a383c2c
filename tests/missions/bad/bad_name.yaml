# expect: 4:16: 'name' must be text, not 42
mission: names
tree:
  dock: {name: 42}
