# truckmpc scenario (schema: docs/scenarios.md). Issue 10: safety in traffic.
name: lead_emergency_brake
description: >-
  A lead vehicle in our lane at 10 m/s, 20.5 m ahead bumper to bumper (the safe distance
  max(20 m, 1 s x 10 m/s + 5 m) plus the controller's 0.5 m margin), brakes to standstill at
  4 m/s^2 (GCDC's emergency deceleration, table 5.3) at t = 10 s; the truck follows at 10 m/s.
  Targets (issue 10): 0 collisions, gap never below r_safe = 5 m, the truck at rest behind it
  without reversing, 0 QP failures.
plants: [four_wheel, bicycle]
duration_s: 40
road:
  type: straight
  length_m: 800
speed:
  profile: constant
  speed_mps: 10
vehicles:
  - name: lead
    along: road
    # centre 20.5 m + half its length ahead of our CoG: the safe distance plus the controller's
    # 0.5 m tightening margin (distance_margin_m), where it holds a lead; the thesis truck's file
    # gives no length, so the controller's gap starts at the CoG (gap_between_bumpers).
    s_m: 22.75
    lane_offset_m: 0
    speed_mps: 10
    length_m: 4.5
    width_m: 1.8
    events:
      - {type: brake, t_s: 10, speed_mps: 0, decel_mps2: 4}
