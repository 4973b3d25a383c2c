# expect: 5:7: missing parameter 'seconds' for 'wait'
mission: pause
tree:
  sequence:
    - wait: {}
