# A small crowded room for the unsafe mission: random tables shifted and a random crowd.
world: crowded
room: {width: 6.0, height: 5.0}
robot: {start: [3.0, 0.6]}
objects:
  - table: {name: t1, at: [1.5, 2.5], radius: 0.5, jitter: 0.3}
  - table: {name: t2, at: [4.5, 2.5], radius: 0.5, jitter: 0.3}
guests:
  - crowd: {count: [6, 12], kinds: {stand: 0.6, wander: 0.4}, speed: [0.3, 0.8]}
