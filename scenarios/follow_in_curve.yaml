# truckmpc scenario (schema: docs/scenarios.md). Issue 10: safety in traffic.
name: follow_in_curve
description: >-
  A slower vehicle (7 m/s) in our lane on the curved Norisring centre line (data/roads/, the road
  and speed profile of real_road.yaml), 60 m ahead along the road; it follows the road's arc
  length, so it stays in the lane through the curves.
plants: [four_wheel, bicycle]
duration_s: 60
road:
  type: csv
  file: data/roads/Norisring_centre.csv
  noise_std_m: 0.05
speed:
  profile: road
  speed_limit_mps: 13.89
  max_lateral_accel_mps2: 1.6
  max_accel_mps2: 0.7
  max_decel_mps2: 0.7
  max_jerk_mps3: 0.5
  min_speed_mps: 2.0
controller:
  q_diag: [40, 40, 35, 10, 1, 15]
  qf_diag: [80, 80, 70, 20, 2, 30]
  r_diag: [1, 16]
vehicles:
  - name: slower
    along: road
    s_m: 62.25
    speed_mps: 7
    length_m: 4.5
    width_m: 1.8
