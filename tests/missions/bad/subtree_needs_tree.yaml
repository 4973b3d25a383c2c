# expect: 5:5: subtree 'halt' needs a mapping with 'tree:'
mission: no body
define:
  halt:
    params: {}
tree: halt
