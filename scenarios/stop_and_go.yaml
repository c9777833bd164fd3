# truckmpc scenario (schema: docs/scenarios.md). Issue 10: safety in traffic.
name: stop_and_go
description: >-
  A lead vehicle in our lane at 10 m/s, 20.5 m ahead bumper to bumper (the safe distance plus
  the controller's 0.5 m margin), stops and restarts three times: from t = 10 s it brakes at
  2 m/s^2 to standstill, stands for 5 s, drives off at 1 m/s^2 to 10 m/s and cruises 10 s before
  the next cycle. Targets (issue 10): 0 collisions,
  0 violations, no creep at standstill.
plants: [four_wheel, bicycle]
duration_s: 110
road:
  type: straight
  length_m: 1500
speed:
  profile: constant
  speed_mps: 10
vehicles:
  - name: lead
    along: road
    s_m: 22.75
    speed_mps: 10
    length_m: 4.5
    width_m: 1.8
    events:
      - {type: stop_and_go, t_s: 10, cycles: 3, decel_mps2: 2, stop_s: 5, accel_mps2: 1,
         speed_mps: 10, cruise_s: 10}
