# expect: 4:1: duplicate key 'limits' (first defined at line 3)
mission: twice
limits: {speed: 0.1}
limits: {speed: 0.2}
tree: dock
