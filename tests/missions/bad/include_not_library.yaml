# expect: lib/full_mission.yaml:2:1: 'tree' is not allowed in an included file
mission: include a mission
include: lib/full_mission.yaml
tree: dock
