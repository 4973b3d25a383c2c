# yaml-language-server: $schema=../docs/schema/mission.schema.json
# The rhombus (missions/rhombus.yaml) at the spill limit: the S-curve shaped for the robot's
# glass (a ZV shaper on its first slosh mode, docs/motion.md#the-slosh-profile), at the
# accel and jerk that keep the peak rise under half the freeboard (bench/motion_quality.py).
mission: rhombus_slosh
description: four diagonal legs back to the start, slosh-shaped S-curves at the spill margin
limits: {speed: 0.5, accel: 1.4, jerk: 64, profile: slosh, emergency: {accel: 1.4, jerk: 64}}
world: open
tree:
  selector:
    # an obstacle closer than 20 cm ahead stops the robot; the leg goes on once clear for 1 s
    - estop_guard: {range: 0.2, mode: resume, clear_for: 1.0}
    - sequence:
        - move: {by: [1.03, 1.03]}
        - move: {by: [1.03, -1.03]}
        - move: {by: [-1.03, -1.03]}
        - move: {by: [-1.03, 1.03]}
