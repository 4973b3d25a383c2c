# expect: 5:7: unknown node type 'crusie'; did you mean 'cruise'?
mission: typo
tree:
  sequence:
    - crusie: {dock_range: 0.8}
