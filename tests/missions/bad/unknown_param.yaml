# expect: 5:16: unknown parameter 'dock_rnage' for 'cruise'; did you mean 'dock_range'?
mission: typo
tree:
  sequence:
    - cruise: {dock_rnage: 0.8}
