# truckmpc scenario (schema: docs/scenarios.md). Thesis reference: section 6.4, table 6.4, figures 6.12, 6.13.
name: real_road
description: >-
  Real road centre lines (data/roads/), smoothed, with a speed profile under a 50 km/h limit and
  the GCDC limits |a_lat| <= 2 m/s^2 (table 5.3), |a_long| <= 1 m/s^2, and the weights of table 6.4.
plants: [bicycle, four_wheel]
duration_s: auto
road:
  type: csv
  file: data/roads/Norisring_centre.csv
speed:
  profile: road
  speed_limit_mps: 13.89
  # 80 % of the GCDC limit (table 5.3), leaving the controller room to correct within 2 m/s^2,
  # as the thesis kept its acceleration reference at 0.7 of the 1 m/s^2 limit (section 6.1).
  max_lateral_accel_mps2: 1.6
  max_accel_mps2: 0.7
  max_decel_mps2: 0.7
  max_jerk_mps3: 0.5
  min_speed_mps: 2.0
controller:
  q_diag: [40, 40, 35, 10, 1, 15]
  qf_diag: [80, 80, 70, 20, 2, 30]
  r_diag: [1, 16]
variants:
  - name: norisring
    road: {type: csv, file: data/roads/Norisring_centre.csv, noise_std_m: 0.05}
  - name: munich_urban
    road: {type: csv, file: data/roads/DEU_Muc_urban_centre.csv, noise_std_m: 0.05}
  - name: hhr_racetrack
    road: {type: csv, file: data/roads/DEU_Hhr_racetrack_centre.csv, noise_std_m: 0.05}
