# expect: 7:29: unknown subtree parameter '$dy' in 'leg'
mission: legs
define:
  leg:
    params:
      dx: {unit: m}
    tree: {move: {by: [$dx, $dy]}}
tree:
  sequence:
    - leg: {dx: 1}
