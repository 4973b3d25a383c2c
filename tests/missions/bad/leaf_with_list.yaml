# expect: 4:3: 'serve' takes a mapping of parameters, not a list
mission: shapes
tree:
  serve: [10]
