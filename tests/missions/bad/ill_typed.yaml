# expect: 5:24: 'seconds' must be a number (in s), not the text 'ten'
mission: serve
tree:
  sequence:
    - serve: {seconds: ten}
