# truckmpc sweep (schema: docs/sweeps.md): the throughput measurement of docs/sweeps.md on runs
# of a typical length: the thesis' lane change (25 s at 10 m/s, four-wheel plant, about 60 ms of
# CPU a run) instead of throughput_sweep.yaml's 5 s straight road (10 ms a run), where Dask's
# fixed cost per task weighs most. 10 noise levels x 10 noise seeds x 10 start offsets.
name: throughput_sweep_lane_change
scenario: ../lane_change.yaml
plant: four_wheel
parameters:
  - key: noise.position_std_m
    grid: {from: 0.05, to: 0.5, count: 10}
  - key: seed
    grid: {from: 1, to: 10, step: 1}
  - key: initial.lateral_offset_m
    grid: {from: -0.9, to: 0.9, count: 10}
plot_metrics: [lateral_error_max_m, lateral_error_mean_m]
