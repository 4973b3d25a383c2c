mission: other
tree: dock
