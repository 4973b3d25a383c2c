# expect: 5:28: 'dock_range': unknown unit 'furlongs'
mission: units
tree:
  sequence:
    - cruise: {dock_range: 30 furlongs}
