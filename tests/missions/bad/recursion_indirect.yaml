# expect: 8:23: subtree 'ping' uses itself: ping -> pong -> ping
mission: ping pong
define:
  ping:
    tree: {sequence: [dock, pong]}
  pong:
    tree:
      invert: {child: ping}
tree: ping
