# expect: 6:7: YAML aliases (*name) are not allowed; use 'define:' to reuse a subtree
mission: reuse
tree:
  sequence:
    - &leg {move: {by: [1, 0]}}
    - *leg
