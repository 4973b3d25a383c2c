# expect: 3:10: 'profile' must be one of optimal, seed, not the text 'optimum'; did you mean 'optimal'?
mission: choices
profile: optimum
tree: dock
