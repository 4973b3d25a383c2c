# expect: 2:1: a mission file is a mapping (mission:, tree:, ...), not a list
- mission: listed
- tree: dock
