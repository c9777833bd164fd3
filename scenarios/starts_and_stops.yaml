# truckmpc scenario (schema: docs/scenarios.md). Issue 11 item 5: every start and stop a truck
# makes. Targets (four-wheel plant, table 6.4 weights; report.md, section "Starts, stops and
# continuous-curvature manoeuvres"): from standstill to 10 m/s on a straight road in <= 15 s with
# |a| <= 1 m/s^2 and no reversing; a 30 deg heading error at 10 m/s recovered (|lateral error| <
# 0.1 m for good) with |a_y| <= 2 m/s^2; a stop at the end of the road (and at a stop line).
name: starts_and_stops
description: >-
  A start from standstill (the speed profile's launch: 0 -> 10 m/s in 10 / a + a / jerk = 14.1 s
  at a = 0.8 m/s^2), a start at 10 m/s with the truck turned 30 deg off the road, a stop at the
  end of the road and a stop at a stop line, on straight roads.
plants: [four_wheel]
duration_s: 30
road:
  type: straight
  length_m: 400
speed:
  profile: road
  speed_limit_mps: 10
  # 80 % of the controller's +-1 m/s^2 (table 5.2), leaving it room to correct within the limit
  # (as real_road.yaml; at 1.0 the reference asks the bound itself, the truck falls 6.8 m behind
  # and overshoots to 12.8 m/s catching up).
  max_accel_mps2: 0.8
  max_decel_mps2: 0.8
  max_jerk_mps3: 0.5
controller:
  q_diag: [40, 40, 35, 10, 1, 15]
  qf_diag: [80, 80, 70, 20, 2, 30]
  r_diag: [1, 16]
variants:
  - name: standstill_start
    initial: {speed_mps: 0}
  # Starts at the limit, 10 m/s (the road profile on a straight is then constant), with the
  # complete a_y = v_y_dot + v_x psi_dot in the lateral-acceleration limit (as offset_start's
  # "ay_on" runs): recovering 30 deg within |a_y| <= 2 m/s^2 needs a wide arc (radius v^2 / a_y
  # = 50 m), so the truck swings several metres out before it is back on the path.
  - name: heading_error_30deg
    duration_s: 20
    initial: {heading_error_deg: 30}
    controller: {lateral_accel_transient: true}
  # The same with the first design's a_y limit (v_x psi_dot only at every speed, without the
  # steering step's jump): it comes back sooner and closer, at a lateral acceleration far above
  # 2 m/s^2 (report.md).
  - name: heading_error_30deg_steady_ay_limit
    duration_s: 20
    initial: {heading_error_deg: 30}
    controller:
      lateral_accel_transient_from_mps: 1000
      lateral_accel_transient_full_mps: 1000
      lateral_accel_steering_step: false
  - name: stop_at_end
    road: {type: straight, length_m: 250}
    duration_s: 35
    speed: {stop_at_end: true}
  - name: stop_line
    road: {type: straight, length_m: 400}
    duration_s: 35
    speed: {stop_line_s_m: 200}
  # A start from standstill 100 m along the road (initial.s_m), stopping at its end.
  - name: standstill_start_mid_road
    road: {type: straight, length_m: 400}
    duration_s: 50
    initial: {speed_mps: 0, s_m: 100}
    speed: {stop_at_end: true}
