# expect: 10:17: 'dx' is time (s) but must be length (m)
mission: legs
define:
  leg:
    params:
      dx: {unit: m}
    tree: {move: {by: [$dx, 0]}}
tree:
  sequence:
    - leg: {dx: 2 s}
