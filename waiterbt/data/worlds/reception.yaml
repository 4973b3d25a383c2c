# A reception in the ballroom (ballroom_random.yaml): the same 12 x 10 m room, bar, black
# speaker, goals and tables (each jittered up to 30 cm per seed), but the guests come and go
# over the evening instead of all being there from the start (docs/worlds.md, "Arrivals and
# departures"). The numbers are chosen for the 10-minute (600 s) missions cocktail.yaml and
# evening.yaml:
#
# - 2 to 4 early guests at the bar, in within the first minute (arrive 0-60 s) and staying:
#   someone to serve from the start, where the robot restocks;
# - 12 to 20 guests on the floor (stand 0.5, wander 0.35, walk 0.15) arriving over the first
#   8 minutes (0-480 s) and staying: the last come with 2 minutes left, time enough for a
#   waiter who notices newcomers to reach them, so the longest wait measures how quickly the
#   robot finds the new faces;
# - 3 to 6 guests who drop in during the first 4 minutes (0-240 s) and leave 2 to 5 minutes
#   later (stay 120-300 s), all before the end: a slow waiter misses them (their wait ends
#   when they leave, docs/serving.md).
#
# At most 30 guests, as in ballroom_random.yaml, but fewer at any one time. Thirst 30 to 90 %.
# `waiterbt run MISSION --world missions/worlds/reception.yaml --seed S` always replays the
# same evening, arrivals and departures included, for the same S.
world: reception
room: {width: 12.0, height: 10.0}
robot: {start: [6.0, 0.7]}
goals: [[4.25, 3.0], [7.75, 3.0], [4.25, 6.5], [7.75, 6.5], [6.0, 8.3]]
objects:
  - box: {name: bar, at: [6.0, 9.7], size: [4.0, 0.6]}
  - box: {name: speaker, at: [11.6, 0.4], size: [0.5, 0.5], black: true}
  - table: {name: table 1, at: [2.5, 3.0], radius: 0.6, jitter: 30 cm}
  - table: {name: table 2, at: [6.0, 3.0], radius: 0.6, jitter: 30 cm}
  - table: {name: table 3, at: [9.5, 3.0], radius: 0.6, jitter: 30 cm}
  - table: {name: table 4, at: [2.5, 6.5], radius: 0.6, jitter: 30 cm}
  - table: {name: table 5, at: [6.0, 6.5], radius: 0.6, jitter: 30 cm}
  - table: {name: table 6, at: [9.5, 6.5], radius: 0.6, jitter: 30 cm}
  - table: {name: table 7, at: [4.25, 4.75], radius: 0.6, jitter: 30 cm}
  - table: {name: table 8, at: [7.75, 4.75], radius: 0.6, jitter: 30 cm}
guests:
  - crowd:
      name: early at the bar
      count: [2, 4]
      area: [[3.5, 8.0], [8.5, 9.4]]
      kinds: {stand: 1}
      radius: [0.2, 0.3]
      thirst: [0.3, 0.9]
      arrive: [0 s, 60 s]
  - crowd:
      name: arriving
      count: [12, 20]
      area: [[0.3, 0.3], [11.7, 9.7]]
      kinds: {stand: 0.5, wander: 0.35, waypoints: 0.15}
      radius: [0.2, 0.3]
      speed: [0.3, 0.9]
      pause: [2 s, 8 s]
      points: [2, 4]
      keep_clear: 1.0 m
      thirst: [0.3, 0.9]
      arrive: [0 s, 8 min]
  - crowd:
      name: dropping in
      count: [3, 6]
      area: [[0.3, 0.3], [11.7, 9.7]]
      kinds: {stand: 0.6, wander: 0.4}
      radius: [0.2, 0.3]
      speed: [0.3, 0.9]
      pause: [2 s, 8 s]
      keep_clear: 1.0 m
      thirst: [0.3, 0.9]
      arrive: [0 s, 4 min]
      stay: [2 min, 5 min]
