# expect: 4:3: 'cruise' is a built-in node type; pick another name
mission: shadow
define:
  cruise:
    tree: dock
tree: dock
