# truckmpc sweep (schema: docs/sweeps.md): the 1,000-run throughput measurement of
# docs/sweeps.md. A short base (the straight road at 10 m/s for 5 s, bicycle plant) so that
# 1,000 runs take minutes: 10 noise levels x 10 noise seeds x 10 start offsets.
name: throughput_sweep
scenario: ../straight.yaml
plant: bicycle
set:
  duration_s: 5
parameters:
  - key: noise.position_std_m
    grid: {from: 0.05, to: 0.5, count: 10}
  - key: seed
    grid: {from: 1, to: 10, step: 1}
  - key: initial.lateral_offset_m
    grid: {from: -0.9, to: 0.9, count: 10}
plot_metrics: [lateral_error_max_m, lateral_error_mean_m]
