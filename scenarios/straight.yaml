# truckmpc scenario (schema: docs/scenarios.md). Thesis reference: section 6.1, table 6.1.
name: straight
description: Follow a straight road at a constant 10 m/s.
plants: [four_wheel, bicycle]
duration_s: 30
controller:
  # The thesis' soft heading bound (eq. 3.22; the default bounds the course error instead).
  soft_bound_course: false
road:
  type: straight
  length_m: 400
speed:
  profile: constant
  speed_mps: 10
