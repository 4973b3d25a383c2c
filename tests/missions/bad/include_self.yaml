# expect: 3:10: include cycle: include_self.yaml -> include_self.yaml
mission: loop
include: include_self.yaml
tree: dock
