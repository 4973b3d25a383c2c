# expect: 3:11: value resolves to !!timestamp; quote it to make it a string
mission: dated
duration: 2024-01-01
tree: dock
