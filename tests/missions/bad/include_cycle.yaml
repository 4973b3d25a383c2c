# expect: lib/cycle_b.yaml:2:10: include cycle: cycle_a.yaml -> cycle_b.yaml -> cycle_a.yaml
mission: loop
include: [lib/cycle_a.yaml]
tree: dock
