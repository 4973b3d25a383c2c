# expect: 9:31: 'Dock' would stop 0.2 m from the obstacle, inside the e-stop range 0.3 m of 'Estop Guard' (line 7)
mission: dock too close
tree:
  repeat:
    child:
      selector:
        - estop_guard: {range: 0.3}
        - sequence:
            - dock: {stop_at: 0.2}
