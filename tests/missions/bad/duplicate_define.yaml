# expect: 5:3: subtree 'halt' is already defined at tests/missions/bad/lib/stop.yaml:2:3
mission: twice
include: lib/stop.yaml
define:
  halt:
    tree: decelerate
tree: halt
