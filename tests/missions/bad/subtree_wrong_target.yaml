# expect: 10:21: 'speed' is length (m) but must be speed (m/s); in subtree 'go' used at tests/missions/bad/subtree_wrong_target.yaml:10:7
mission: legs
define:
  go:
    params:
      how_far: {unit: m}
    tree: {move: {by: [1, 0], speed: $how_far}}
tree:
  sequence:
    - go: {how_far: 2}
