# truckmpc scenario (schema: docs/scenarios.md). Thesis reference: section 6.2, table 6.2, figure 6.8.
name: offset_start
description: >-
  Start 1.0, 1.2 or 1.3 m to the left of a straight path at 10 m/s, with the three weight sets of
  table 6.2 (Q_psi = Q_yawrate = 1, 5, 20), with the lateral-acceleration limit off (as the
  thesis) and on — "on" with the complete a_y = v_y_dot + v_x psi_dot in the limit
  (lateral_accel_transient), so that the limit holds through the steering transient.
plants: [four_wheel]
duration_s: 20
road:
  type: straight
  length_m: 300
speed:
  profile: constant
  speed_mps: 10
controller:
  # The thesis' soft heading bound (eq. 3.22; the default bounds the course error instead).
  soft_bound_course: false
  r_diag: [1, 10]
variants:
  - name: w1_1.0m_ay_off
    initial: {lateral_offset_m: 1.0}
    controller: {q_diag: [25, 25, 1, 15, 1, 1], qf_diag: [50, 50, 2, 30, 2, 2], lateral_accel_limit: false}
  - name: w1_1.2m_ay_off
    initial: {lateral_offset_m: 1.2}
    controller: {q_diag: [25, 25, 1, 15, 1, 1], qf_diag: [50, 50, 2, 30, 2, 2], lateral_accel_limit: false}
  - name: w1_1.3m_ay_off
    initial: {lateral_offset_m: 1.3}
    controller: {q_diag: [25, 25, 1, 15, 1, 1], qf_diag: [50, 50, 2, 30, 2, 2], lateral_accel_limit: false}
  - name: w5_1.0m_ay_off
    initial: {lateral_offset_m: 1.0}
    controller: {q_diag: [25, 25, 5, 15, 1, 5], qf_diag: [50, 50, 10, 30, 2, 10], lateral_accel_limit: false}
  - name: w5_1.2m_ay_off
    initial: {lateral_offset_m: 1.2}
    controller: {q_diag: [25, 25, 5, 15, 1, 5], qf_diag: [50, 50, 10, 30, 2, 10], lateral_accel_limit: false}
  - name: w5_1.3m_ay_off
    initial: {lateral_offset_m: 1.3}
    controller: {q_diag: [25, 25, 5, 15, 1, 5], qf_diag: [50, 50, 10, 30, 2, 10], lateral_accel_limit: false}
  - name: w20_1.0m_ay_off
    initial: {lateral_offset_m: 1.0}
    controller: {q_diag: [25, 25, 20, 15, 1, 20], qf_diag: [50, 50, 40, 30, 2, 40], lateral_accel_limit: false}
  - name: w20_1.2m_ay_off
    initial: {lateral_offset_m: 1.2}
    controller: {q_diag: [25, 25, 20, 15, 1, 20], qf_diag: [50, 50, 40, 30, 2, 40], lateral_accel_limit: false}
  - name: w20_1.3m_ay_off
    initial: {lateral_offset_m: 1.3}
    controller: {q_diag: [25, 25, 20, 15, 1, 20], qf_diag: [50, 50, 40, 30, 2, 40], lateral_accel_limit: false}
  - name: w1_1.0m_ay_on
    initial: {lateral_offset_m: 1.0}
    controller: {q_diag: [25, 25, 1, 15, 1, 1], qf_diag: [50, 50, 2, 30, 2, 2], lateral_accel_limit: true, lateral_accel_transient: true}
  - name: w1_1.2m_ay_on
    initial: {lateral_offset_m: 1.2}
    controller: {q_diag: [25, 25, 1, 15, 1, 1], qf_diag: [50, 50, 2, 30, 2, 2], lateral_accel_limit: true, lateral_accel_transient: true}
  - name: w1_1.3m_ay_on
    initial: {lateral_offset_m: 1.3}
    controller: {q_diag: [25, 25, 1, 15, 1, 1], qf_diag: [50, 50, 2, 30, 2, 2], lateral_accel_limit: true, lateral_accel_transient: true}
  - name: w5_1.0m_ay_on
    initial: {lateral_offset_m: 1.0}
    controller: {q_diag: [25, 25, 5, 15, 1, 5], qf_diag: [50, 50, 10, 30, 2, 10], lateral_accel_limit: true, lateral_accel_transient: true}
  - name: w5_1.2m_ay_on
    initial: {lateral_offset_m: 1.2}
    controller: {q_diag: [25, 25, 5, 15, 1, 5], qf_diag: [50, 50, 10, 30, 2, 10], lateral_accel_limit: true, lateral_accel_transient: true}
  - name: w5_1.3m_ay_on
    initial: {lateral_offset_m: 1.3}
    controller: {q_diag: [25, 25, 5, 15, 1, 5], qf_diag: [50, 50, 10, 30, 2, 10], lateral_accel_limit: true, lateral_accel_transient: true}
  - name: w20_1.0m_ay_on
    initial: {lateral_offset_m: 1.0}
    controller: {q_diag: [25, 25, 20, 15, 1, 20], qf_diag: [50, 50, 40, 30, 2, 40], lateral_accel_limit: true, lateral_accel_transient: true}
  - name: w20_1.2m_ay_on
    initial: {lateral_offset_m: 1.2}
    controller: {q_diag: [25, 25, 20, 15, 1, 20], qf_diag: [50, 50, 40, 30, 2, 40], lateral_accel_limit: true, lateral_accel_transient: true}
  - name: w20_1.3m_ay_on
    initial: {lateral_offset_m: 1.3}
    controller: {q_diag: [25, 25, 20, 15, 1, 20], qf_diag: [50, 50, 40, 30, 2, 40], lateral_accel_limit: true, lateral_accel_transient: true}
