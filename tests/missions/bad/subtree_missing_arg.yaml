# expect: 9:3: missing parameter 'dx' for subtree 'leg'
mission: legs
define:
  leg:
    params:
      dx: {unit: m}
    tree: {move: {by: [$dx, 0]}}
tree:
  leg
