# truckmpc sweep (schema: docs/sweeps.md): the lateral-position weight and the horizon of the
# thesis' lane change (table 5.4's Q = diag(25, 25, 5, 15, 1, 5), H = 18), on the bicycle plant.
name: weight_sweep
description: >-
  Lateral weight q_Y from 1 to 100 (log-spaced list) times horizons 10, 18 and 26 on the 3.5 m
  lane change at 10 m/s; 15 runs.
scenario: ../lane_change.yaml
plant: bicycle
set:
  # The base of the swept entries: the controller's default weights (table 5.4), written out so
  # that one entry of the list can be varied.
  controller.q_diag: [25, 25, 5, 15, 1, 5]
parameters:
  - key: controller.q_diag.1
    values: [1, 3, 10, 30, 100]
  - key: controller.horizon
    grid: {from: 10, to: 26, step: 8}
plot_metrics: [lateral_error_max_m, lateral_error_mean_m, max_lateral_accel_mps2, max_jerk_mps3]
