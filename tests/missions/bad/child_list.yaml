# expect: 6:7: 'child' takes one node, not a list
mission: decorator
tree:
  repeat:
    child:
      - dock
      - serve
