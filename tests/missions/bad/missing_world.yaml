# expect: 3:8: world file 'worlds/nowhere.yaml' not found
mission: lost
world: worlds/nowhere.yaml
tree: dock
