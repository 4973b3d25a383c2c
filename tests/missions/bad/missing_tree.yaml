# expect: 1:1: missing 'tree:'
mission: treeless
limits: {speed: 0.1}
