# truckmpc scenario (schema: docs/scenarios.md). Issue 11 item 4: the lane change and the turn
# with continuous curvature and bounded curvature rate (docs/references.md), the default shape of
# new scenarios. Targets (four-wheel plant, table 6.4 weights; report.md): the lane change at 10
# and at 25 m/s with Delta-y max <= 0.010 m and |a_y| <= 2 m/s^2 at every plant step.
name: continuous_curvature
description: >-
  A 3.5 m lane change in 6 s along a septic-polynomial offset at 10 and 25 m/s, and a 90 deg
  clothoid - arc - clothoid turn (radius 25 m, clothoids of 20 m) slowed to 6 m/s.
plants: [four_wheel]
duration_s: 25
# Every variant gives its road.
road:
  type: lane_change
speed:
  profile: constant
  speed_mps: 10
controller:
  q_diag: [40, 40, 35, 10, 1, 15]
  qf_diag: [80, 80, 70, 20, 2, 30]
  r_diag: [1, 16]
variants:
  - name: lane_change_10mps
    road: {side: left, lane_width_m: 3.5, lane_change_time_s: 6, lead_in_m: 50, lead_out_m: 300}
  - name: lane_change_25mps
    duration_s: 20
    road: {side: left, lane_width_m: 3.5, lane_change_time_s: 6, lead_in_m: 100, lead_out_m: 400}
    speed: {speed_mps: 25}
  - name: turn_clothoid
    duration_s: 40
    road:
      type: turn
      side: left
      radius_m: 25
      clothoid_length_m: 20
      approach_length_m: 150
      exit_length_m: 150
    speed: {profile: curve, speed_mps: 10, curve_speed_mps: 6, max_accel_mps2: 0.7, max_jerk_mps3: 0.5}
