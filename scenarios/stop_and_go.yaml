# truckmpc scenario (schema: docs/scenarios.md). Issue 10: safety in traffic.
name: stop_and_go
description: >-
  A lead vehicle in our lane at 10 m/s, 15.5 m ahead bumper to bumper (the safe distance
  1 s x 10 m/s + 5 m plus the controller's 0.5 m margin), stops and restarts three times: from t = 10 s it brakes at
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
controller:
  # GCDC's longitudinal envelope (issue 10): the safe distance d_safe = h v + r of eq. 3.29
  # without the thesis' 20 m floor (table 5.2's d_min), comfort limits |a| <= 2 m/s^2 (table 5.3);
  # the safety layer may brake to 4 m/s^2 in an emergency.
  min_distance_m: 0
  accel_min_mps2: -2
  accel_max_mps2: 2
vehicles:
  - name: lead
    along: road
    # Its centre 15.5 m + half its length ahead of our front bumper, which is l_f + 1 m ahead of
    # the CoG (the thesis truck's file gives no length: ChassisParams::frontBumperM): the safe
    # distance plus the controller's 0.5 m tightening margin (distance_margin_m).
    s_m: 21.25
    speed_mps: 10
    length_m: 4.5
    width_m: 1.8
    events:
      - {type: stop_and_go, t_s: 10, cycles: 3, decel_mps2: 2, stop_s: 5, accel_mps2: 1,
         speed_mps: 10, cruise_s: 10}
