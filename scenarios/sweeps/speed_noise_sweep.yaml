# truckmpc sweep (schema: docs/sweeps.md): seeded random draws. The thesis' straight road with
# white position noise: 4 noise levels times 5 seeds times 2 random start offsets; a short
# 10 s run (the 1,000-run throughput measurement of docs/sweeps.md uses the same base).
name: speed_noise_sweep
description: >-
  Position noise sigma 0.1 ... 0.4 m, five noise seeds, and two lateral start offsets drawn
  uniformly in [-1, 1] m, on the straight road at 10 m/s for 10 s; 40 runs.
scenario: ../straight.yaml
plant: bicycle
seed: 7
set:
  duration_s: 10
parameters:
  - key: noise.position_std_m
    grid: {from: 0.1, to: 0.4, count: 4}
  - key: seed
    values: [1, 2, 3, 4, 5]
  - key: initial.lateral_offset_m
    random: {distribution: uniform, low: -1.0, high: 1.0, count: 2}
plot_metrics: [lateral_error_max_m, lateral_error_mean_m, time_to_trajectory_s]
