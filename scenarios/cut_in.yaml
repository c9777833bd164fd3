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
