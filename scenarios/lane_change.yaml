# truckmpc scenario (schema: docs/scenarios.md). Thesis reference: section 6.1, table 6.1, figures 6.1, 6.2, 6.4.
name: lane_change
description: Change to the left lane (3.5 m) in about 6 s at a constant 10 m/s.
plants: [four_wheel, bicycle]
duration_s: 25
controller:
  # The thesis' soft heading bound (eq. 3.22; the default bounds the course error instead).
  soft_bound_course: false
road:
  type: lane_change
  # The thesis' Bezier curves (table 6.1 reproduction); new scenarios default to continuous_curvature.
  shape: bezier
  side: left
  lane_width_m: 3.5
  lane_change_time_s: 6
  c: 0.5
  lead_in_m: 50
  lead_out_m: 200
speed:
  profile: constant
  speed_mps: 10
