# expect: 5:7: a node is a one-key mapping {type: params}, found 2 keys: move, by; indent 'by' under 'move'
mission: indentation
tree:
  sequence:
    - move:
      by: [1, 0]
