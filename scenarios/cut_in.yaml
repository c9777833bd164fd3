# truckmpc scenario (schema: docs/scenarios.md). Issue 10: safety in traffic.
name: cut_in
description: >-
  A car in the adjacent lane (3.5 m to the left) cuts in at t = 10 s, 15 m ahead of our front
  bumper at our speed minus 1 m/s, moving into our lane over 3 s; the truck drives at 10 m/s.
  Targets (issue 10): 0 collisions; violations only while the cut-in's gap is below d_safe, gap
  back to >= d_safe within 5 s without exceeding the emergency deceleration.
plants: [four_wheel, bicycle]
duration_s: 40
road:
  type: straight
  length_m: 800
speed:
  profile: constant
  speed_mps: 10
controller:
  # GCDC's longitudinal envelope (issue 10): the safe distance d_safe = h v + r of eq. 3.29
  # without the thesis' 20 m floor (table 5.2's d_min), comfort limits |a| <= 2 m/s^2 (table 5.3);
  # the safety layer may brake to 4 m/s^2 in an emergency.
  min_distance_m: 0
  accel_min_mps2: -2
  accel_max_mps2: 2
vehicles:
  - name: cutter
    along: road
    s_m: 60
    lane_offset_m: 3.5
    speed_mps: 9
    length_m: 4.5
    width_m: 1.8
    events:
      - {type: cut_in, t_s: 10, gap_m: 15, relative_speed_mps: -1, duration_s: 3,
         lane_offset_m: 0}
