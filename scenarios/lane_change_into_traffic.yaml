# truckmpc scenario (schema: docs/scenarios.md). Thesis reference: section 6.3, figure 6.11.
name: lane_change_into_traffic
description: >-
  Change to the left lane while a vehicle in that lane, 25 m ahead at 10 m/s, slows to 9 m/s
  during our lane change.
plants: [four_wheel, bicycle]
duration_s: 40
road:
  type: lane_change
  # The thesis' Bezier curves (table 6.1 reproduction); new scenarios default to continuous_curvature.
  shape: bezier
  side: left
  lane_width_m: 3.5
  lane_change_time_s: 6
  lead_in_m: 50
  lead_out_m: 400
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
  - name: target_lane
    x_m: 25
    y_m: 3.5
    speed_mps: 10
    length_m: 0  # the thesis' point vehicle: gaps centre to centre (eq. 3.28, x_P - x_v)
    speed_changes:
      - {t_s: 6, speed_mps: 9, accel_mps2: 0.5}
