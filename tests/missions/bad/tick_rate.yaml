# expect: 3:10: 'tick_hz' must be <= 1000 Hz, got 5000 Hz
mission: fast loop
tick_hz: 5000
tree: dock
