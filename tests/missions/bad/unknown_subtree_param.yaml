# expect: 10:20: unknown parameter 'dz' for subtree 'leg'; known: dx, name
mission: legs
define:
  leg:
    params:
      dx: {unit: m}
    tree: {move: {by: [$dx, 0]}}
tree:
  sequence:
    - leg: {dx: 1, dz: 2}
