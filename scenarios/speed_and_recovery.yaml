# truckmpc scenario (schema: docs/scenarios.md). Issue 13 item 5: the GCDC speed range and large
# initial errors. Targets (four-wheel plant unless stated, table 6.4 weights; report.md, section
# "Speed, offsets and heading errors"): the lane change at 25 m/s with Delta-y max <= 0.05 m and
# |a_y| <= 2 m/s^2; a 1 m offset at 25 m/s converging on both plants; a 3.5 m offset (one lane) at
# 10 m/s recovered (|lateral error| < 0.1 m for good) with |a_y| <= 2 m/s^2.
name: speed_and_recovery
description: >-
  The continuous-curvature lane change and the Norisring at 15, 20 and 25 m/s; starts 1 m off
  the path at 20 and 25 m/s (both plants), 3.5 m off and 10 and 20 deg off the path's heading at
  10 m/s, on straight roads.
plants: [four_wheel]
duration_s: 20
# Every variant gives its road.
road:
  type: straight
speed:
  profile: constant
  speed_mps: 10
controller:
  q_diag: [40, 40, 35, 10, 1, 15]
  qf_diag: [80, 80, 70, 20, 2, 30]
  r_diag: [1, 16]
variants:
  - name: lane_change_15mps
    road: {type: lane_change, side: left, lane_width_m: 3.5, lane_change_time_s: 6, lead_in_m: 60, lead_out_m: 250}
    speed: {speed_mps: 15}
  - name: lane_change_20mps
    road: {type: lane_change, side: left, lane_width_m: 3.5, lane_change_time_s: 6, lead_in_m: 80, lead_out_m: 320}
    speed: {speed_mps: 20}
  - name: lane_change_25mps
    road: {type: lane_change, side: left, lane_width_m: 3.5, lane_change_time_s: 6, lead_in_m: 100, lead_out_m: 400}
    speed: {speed_mps: 25}
  # The Norisring under a speed limit of 15, 20, 25 m/s; the profile keeps |a_lat| <= 1.6 m/s^2
  # in the bends (as real_road.yaml), so the limit is reached on the straights.
  - name: norisring_15mps
    duration_s: auto
    road: {type: csv, file: data/roads/Norisring_centre.csv, noise_std_m: 0.05}
    speed: {profile: road, speed_limit_mps: 15, max_lateral_accel_mps2: 1.6, max_accel_mps2: 0.7, max_decel_mps2: 0.7, max_jerk_mps3: 0.5, min_speed_mps: 2.0}
  - name: norisring_20mps
    duration_s: auto
    road: {type: csv, file: data/roads/Norisring_centre.csv, noise_std_m: 0.05}
    speed: {profile: road, speed_limit_mps: 20, max_lateral_accel_mps2: 1.6, max_accel_mps2: 0.7, max_decel_mps2: 0.7, max_jerk_mps3: 0.5, min_speed_mps: 2.0}
  - name: norisring_25mps
    duration_s: auto
    road: {type: csv, file: data/roads/Norisring_centre.csv, noise_std_m: 0.05}
    speed: {profile: road, speed_limit_mps: 25, max_lateral_accel_mps2: 1.6, max_accel_mps2: 0.7, max_decel_mps2: 0.7, max_jerk_mps3: 0.5, min_speed_mps: 2.0}
  - name: offset_1m_20mps
    road: {type: straight, length_m: 700}
    plants: [four_wheel, bicycle]
    speed: {speed_mps: 20}
    initial: {lateral_offset_m: 1.0}
  - name: offset_1m_25mps
    road: {type: straight, length_m: 700}
    plants: [four_wheel, bicycle]
    duration_s: 25
    speed: {speed_mps: 25}
    initial: {lateral_offset_m: 1.0}
  - name: offset_3.5m_10mps
    road: {type: straight, length_m: 700}
    initial: {lateral_offset_m: 3.5}
  - name: heading_error_10deg
    road: {type: straight, length_m: 700}
    initial: {heading_error_deg: 10}
  - name: heading_error_20deg
    road: {type: straight, length_m: 700}
    initial: {heading_error_deg: 20}
