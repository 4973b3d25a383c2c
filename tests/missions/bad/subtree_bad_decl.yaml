# expect: 6:29: parameter 'dx' of subtree 'leg': a unit needs type float or vec2, not int
mission: legs
define:
  leg:
    params:
      dx: {type: int, unit: m}
    tree: {move: {by: [$dx, 0]}}
tree: {leg: {dx: 1}}
