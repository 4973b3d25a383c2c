# The rhombus of the report (section 3.4): four diagonal legs, built from an included subtree.
mission: rhombus
limits: {speed: 0.1, accel: 0.1, jerk: 0.1}
profile: seed
planar: manhattan
seed_profile: {step: 0.001, accel_period: 0.05, decel_period: 0.5}
include: lib/legs.yaml
tree:
  sequence:
    - leg: {dx: 1.03, dy: 1.03}
    - leg: {dx: 1.03, dy: -1.03}
    - leg: {dx: "-103 cm", dy: -1.03}
    - leg: {dx: -1.03, dy: 1.03, pause: 0}
