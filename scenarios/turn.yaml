# truckmpc scenario (schema: docs/scenarios.md). Thesis reference: section 6.1, table 6.1, figures 4.4, 6.5.
name: turn
description: Left turn at a T-intersection, slowing from 10 to 6 m/s for the curve and back.
plants: [four_wheel, bicycle]
duration_s: 40
controller:
  # The thesis' soft heading bound (eq. 3.22; the default bounds the course error instead).
  soft_bound_course: false
road:
  type: turn
  # The thesis' Bezier curves (table 6.1 reproduction); new scenarios default to continuous_curvature.
  shape: bezier
  side: left
  approach_length_m: 150
  entry_leg_m: 30
  exit_leg_m: 30
  exit_length_m: 200
speed:
  profile: curve
  speed_mps: 10
  curve_speed_mps: 6
  max_accel_mps2: 0.7
  max_jerk_mps3: 0.5
