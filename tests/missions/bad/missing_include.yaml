# expect: 3:11: included file 'lib/nope.yaml' not found
mission: lost
include: [lib/nope.yaml]
tree: dock
