define:
  halt:
    tree: dock
