# expect: 3:1: unknown parameter 'limit' for the mission; did you mean 'limits'?
mission: typo
limit: {speed: 0.1}
tree: dock
