# yaml-language-server: $schema=../docs/schema/mission.schema.json
# The rhombus (missions/rhombus.yaml) at the spill limit: the S-curve shaped for the robot's
# glass (a ZV shaper on its first slosh mode, docs/motion.md#the-slosh-profile), at the top
# speed of the diagonals (the wheel cap, 0.4879 m/s) and the accel and jerk that keep the
# peak rise under half the freeboard, ticking at 100 Hz (bench/min_time_bound.py: 13.80 s,
# 1.018 x the minimum-time bound of the plant; 14.00 s at 20 Hz).
mission: rhombus_slosh
description: four diagonal legs back to the start, slosh-shaped S-curves at the spill margin
tick_hz: 100
limits: {speed: 0.4879, accel: 1.52, jerk: 512, profile: slosh, emergency: {accel: 1.52, jerk: 512}}
world: open
tree:
  selector:
    # an obstacle closer than 30 cm ahead stops the robot (from the glass's state: the
    # slosh profile's emergency stop, 0.10-0.20 m from the top speed at any phase of the
    # sloshing, docs/motion.md#glass-aware-emergency-stops); the leg goes on once clear for 1 s
    - estop_guard: {range: 0.3, mode: resume, clear_for: 1.0}
    - sequence:
        - move: {by: [1.03, 1.03]}
        - move: {by: [1.03, -1.03]}
        - move: {by: [-1.03, -1.03]}
        - move: {by: [-1.03, 1.03]}
