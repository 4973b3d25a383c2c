# expect: 3:8: robot file 'robots/ghost.yaml' not found
mission: lost
robot: robots/ghost.yaml
tree: dock
