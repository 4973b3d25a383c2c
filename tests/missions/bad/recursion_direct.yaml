# expect: 7:11: subtree 'loop' uses itself: loop -> loop
mission: forever
define:
  loop:
    tree:
      sequence:
        - loop
        - dock
tree: loop
