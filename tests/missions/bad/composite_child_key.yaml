# expect: 4:3: 'sequence' needs 'children:'; 'sequence' takes 'children:'
mission: keys
tree:
  sequence: {child: dock}
