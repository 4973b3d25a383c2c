define:
  settle:
    params:
      seconds: {unit: s, min: 0}
    tree:
      wait: {seconds: $seconds}
