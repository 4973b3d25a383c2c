description: second half of a cycle
include: cycle_a.yaml
