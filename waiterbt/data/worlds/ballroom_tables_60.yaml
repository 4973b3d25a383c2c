# The ballroom (ballroom.yaml, the same room) with table service: orders at 60 an
# hour, Poisson arrivals, each from one of the eight tables at random, 1 to 3 drinks
# (docs/serving.md#table-service). The orders draw from their own random stream: the guests,
# the IR and everything else of a seed are those of ballroom.yaml, but for two guests who
# stood at the middle of the bar: it is the robot's pick-up place, kept clear, as a
# restaurant keeps its robot's station clear.
world: ballroom tables
room: {width: 12.0, height: 10.0}
# The robot starts the evening at its station, the pick-up place at the middle of the bar
# (where `navigate: {to: bar}` stops, 0.45 m off the bar), as a restaurant's robot does.
robot: {start: [6.0, 8.7]}
goals: [[4.25, 3.0], [7.75, 3.0], [4.25, 6.5], [7.75, 6.5], [6.0, 8.3]]
objects:
  - box: {name: bar, at: [6.0, 9.7], size: [4.0, 0.6]}
  - box: {name: speaker, at: [11.6, 0.4], size: [0.5, 0.5], black: true}
  - table: {name: table 1, at: [2.5, 3.0], radius: 0.6}
  - table: {name: table 2, at: [6.0, 3.0], radius: 0.6}
  - table: {name: table 3, at: [9.5, 3.0], radius: 0.6}
  - table: {name: table 4, at: [2.5, 6.5], radius: 0.6}
  - table: {name: table 5, at: [6.0, 6.5], radius: 0.6}
  - table: {name: table 6, at: [9.5, 6.5], radius: 0.6}
  - table: {name: table 7, at: [4.25, 4.75], radius: 0.6}
  - table: {name: table 8, at: [7.75, 4.75], radius: 0.6}
guests:
  # at the bar: only at its ends -- the middle is the robot's pick-up place
  - stand: {at: [4.5, 8.95]}
  - stand: {at: [7.5, 8.95]}
  # at the tables
  - stand: {at: [2.5, 3.95]}
  - stand: {at: [3.45, 3.0]}
  - stand: {at: [6.0, 2.15]}
  - stand: {at: [6.95, 3.0]}
  - stand: {at: [9.5, 3.95]}
  - stand: {at: [1.55, 6.5]}
  - stand: {at: [6.0, 7.45]}
  - stand: {at: [5.05, 6.5]}
  - stand: {at: [10.45, 6.5]}
  # mingling
  - wander: {at: [8.0, 0.7], speed: 0.6, pause: 4 s}
  - wander: {at: [11.3, 4.75], speed: 0.5, pause: 6 s}
  - wander: {at: [6.0, 4.75], speed: 0.7, pause: 3 s}
  - wander: {at: [2.0, 8.9], speed: 0.6, pause: 5 s}
  - wander: {at: [10.0, 9.0], speed: 0.4, pause: 8 s}
  - wander: {at: [9.0, 4.75], speed: 0.8, pause: 2 s}
  # walking round the room and between the tables
  - waypoints: {path: [[1.2, 1.5], [10.8, 1.5], [10.8, 8.2], [1.2, 8.2]], speed: 0.7}
  - waypoints: {path: [[10.8, 8.2], [1.2, 8.2], [1.2, 1.5], [10.8, 1.5]], speed: 0.9}
  - waypoints: {path: [[4.25, 1.6], [4.25, 3.4]], speed: 0.5}
  - waypoints: {path: [[7.75, 7.8], [7.75, 5.7]], speed: 0.6}
  - waypoints: {path: [[1.2, 4.75], [3.0, 4.75]], speed: 0.5}
orders:
  - stream: {rate: 60 /h, drinks: [1, 3]}
