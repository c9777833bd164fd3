# truckmpc scenario (schema: docs/scenarios.md). Thesis reference: section 6.3, figure 6.10.
name: follow_slower
description: A preceding vehicle at 9 m/s in our lane while our reference is 10 m/s.
plants: [four_wheel, bicycle]
duration_s: 60
road:
  type: straight
  length_m: 800
speed:
  profile: constant
  speed_mps: 10
# The thesis' reproduction: the time-indexed reference from the re-anchored clock (docs/simulator.md).
replan_reference: false
controller:
  # The thesis' soft heading bound (eq. 3.22; the default bounds the course error instead).
  soft_bound_course: false
  # The thesis' safe distance between positions (eq. 3.28, x_P - x_v), not bumper to bumper.
  gap_between_bumpers: false
  gap_reference: false
vehicles:
  - name: lead
    x_m: 40
    y_m: 0
    speed_mps: 9
    length_m: 0  # the thesis' point vehicle: gaps centre to centre (eq. 3.28, x_P - x_v)
