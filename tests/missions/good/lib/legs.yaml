# A library: definitions only. It includes another library itself.
description: straight legs and pauses for fixed routes
include: common.yaml
define:
  leg:
    description: one straight leg, then a pause
    params:
      dx: {unit: m, doc: displacement along x}
      dy: {unit: m, default: 0}
      pause: {unit: s, default: 1}
    tree:
      sequence:
        name: leg $dx, $dy
        children:
          - move: {by: [$dx, $dy]}
          - settle: {seconds: $pause}
