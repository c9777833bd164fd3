# truckmpc scenario (schema: docs/scenarios.md, docs/montecarlo.md). Not in the thesis: the
# randomized traffic of `truckmpc montecarlo` (issue 10). Each run draws a lead vehicle (its gap,
# speed and braking events) and, in about a third of the runs, a vehicle cutting in from the
# left lane; only physically avoidable draws are kept. `truckmpc run` on this file drives the
# empty road (the drawn vehicles exist only in montecarlo).
name: randomized_traffic
description: >-
  Straight 2 km road at 18 m/s; a randomized lead (gap 25-60 m, 8-20 m/s) brakes up to twice at
  up to 4.5 m/s^2 (draws above the truck's emergency deceleration are rejected) and drives off
  again; a cut-in at a 10-40 m gap and -3..+2 m/s relative speed with probability 0.3.
plants: [four_wheel, bicycle]
duration_s: 35
seed: 1
road:
  type: straight
  length_m: 2000
speed:
  profile: constant
  speed_mps: 18
# The avoidability rule uses the controller's emergency deceleration
# (controller.emergency_decel_mps2, its default: GCDC table 5.3) and r_safe, d_min, h_safe.
randomize:
  avoidable_only: true
  max_attempts: 1000
  lead: {gap_m: [25, 60], speed_mps: [8, 20]}
  brake:
    count: [0, 2]
    t_s: [3, 25]
    decel_mps2: [0.5, 4.5]
    to_speed_fraction: [0, 0.8]
    resume: {after_s: [1, 4], accel_mps2: [0.5, 1.5]}
  cut_in:
    probability: 0.3
    t_s: [5, 25]
    gap_m: [10, 40]
    relative_speed_mps: [-3, 2]
    duration_s: [3, 6]
    lane_offset_m: 3.5
    settling_s: 5
