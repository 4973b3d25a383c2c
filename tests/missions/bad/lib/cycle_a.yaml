description: first half of a cycle
include: cycle_b.yaml
