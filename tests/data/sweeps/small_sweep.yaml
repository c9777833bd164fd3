# A small sweep for the tests (tests/experiments/test_sweep.cpp, tests/python/test_sweep_dask.py):
# 3 speeds x 2 lateral weights x 4 noise seeds on a 3 s straight road with position noise.
name: small_sweep
scenario: ../../../scenarios/straight.yaml
plant: bicycle
set:
  duration_s: 3
  noise: {position_std_m: 0.2}
  controller.q_diag: [25, 25, 5, 15, 1, 5]
parameters:
  - key: speed.speed_mps
    values: [8, 10, 12]
  - key: controller.q_diag.1
    values: [10, 40]
  - key: seed
    grid: {from: 1, to: 4, step: 1}
