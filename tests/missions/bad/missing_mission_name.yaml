# expect: 1:1: missing parameter 'mission' for the mission
limits: {speed: 0.1}
tree: dock
