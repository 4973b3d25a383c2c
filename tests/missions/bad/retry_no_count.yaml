# expect: 4:3: missing parameter 'count' for 'retry'
mission: retry
tree:
  retry: {child: dock}
