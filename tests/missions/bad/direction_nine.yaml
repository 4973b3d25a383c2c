# expect: 4:27: 'direction' must be <= 8, got 9
mission: nine
tree:
  accelerate: {direction: 9}
