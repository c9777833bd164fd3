# truckmpc scenario (schema: docs/scenarios.md). Thesis reference: section 6.2, table 6.3, figure 6.9.
name: noise
description: >-
  White Gaussian noise of sigma = 0.1 ... 0.4 m on the X and Y the controller sees, five seeds
  each, on a straight road at 10 m/s; the controller sees the noisy positions (as the thesis), or
  (kf_ variants) the output of a Kalman filter that fuses them with odometry (0.05 m/s noise).
plants: [four_wheel]
duration_s: 30
road:
  type: straight
  length_m: 400
speed:
  profile: constant
  speed_mps: 10
variants:
  - {name: sigma_0.1_seed_1, noise: {position_std_m: 0.1, estimator: none}, seed: 1}
  - {name: sigma_0.1_seed_2, noise: {position_std_m: 0.1, estimator: none}, seed: 2}
  - {name: sigma_0.1_seed_3, noise: {position_std_m: 0.1, estimator: none}, seed: 3}
  - {name: sigma_0.1_seed_4, noise: {position_std_m: 0.1, estimator: none}, seed: 4}
  - {name: sigma_0.1_seed_5, noise: {position_std_m: 0.1, estimator: none}, seed: 5}
  - {name: sigma_0.2_seed_1, noise: {position_std_m: 0.2, estimator: none}, seed: 1}
  - {name: sigma_0.2_seed_2, noise: {position_std_m: 0.2, estimator: none}, seed: 2}
  - {name: sigma_0.2_seed_3, noise: {position_std_m: 0.2, estimator: none}, seed: 3}
  - {name: sigma_0.2_seed_4, noise: {position_std_m: 0.2, estimator: none}, seed: 4}
  - {name: sigma_0.2_seed_5, noise: {position_std_m: 0.2, estimator: none}, seed: 5}
  - {name: sigma_0.3_seed_1, noise: {position_std_m: 0.3, estimator: none}, seed: 1}
  - {name: sigma_0.3_seed_2, noise: {position_std_m: 0.3, estimator: none}, seed: 2}
  - {name: sigma_0.3_seed_3, noise: {position_std_m: 0.3, estimator: none}, seed: 3}
  - {name: sigma_0.3_seed_4, noise: {position_std_m: 0.3, estimator: none}, seed: 4}
  - {name: sigma_0.3_seed_5, noise: {position_std_m: 0.3, estimator: none}, seed: 5}
  - {name: sigma_0.4_seed_1, noise: {position_std_m: 0.4, estimator: none}, seed: 1}
  - {name: sigma_0.4_seed_2, noise: {position_std_m: 0.4, estimator: none}, seed: 2}
  - {name: sigma_0.4_seed_3, noise: {position_std_m: 0.4, estimator: none}, seed: 3}
  - {name: sigma_0.4_seed_4, noise: {position_std_m: 0.4, estimator: none}, seed: 4}
  - {name: sigma_0.4_seed_5, noise: {position_std_m: 0.4, estimator: none}, seed: 5}
  - {name: kf_sigma_0.1_seed_1, noise: {position_std_m: 0.1, estimator: odometry_kalman}, seed: 1}
  - {name: kf_sigma_0.1_seed_2, noise: {position_std_m: 0.1, estimator: odometry_kalman}, seed: 2}
  - {name: kf_sigma_0.1_seed_3, noise: {position_std_m: 0.1, estimator: odometry_kalman}, seed: 3}
  - {name: kf_sigma_0.1_seed_4, noise: {position_std_m: 0.1, estimator: odometry_kalman}, seed: 4}
  - {name: kf_sigma_0.1_seed_5, noise: {position_std_m: 0.1, estimator: odometry_kalman}, seed: 5}
  - {name: kf_sigma_0.2_seed_1, noise: {position_std_m: 0.2, estimator: odometry_kalman}, seed: 1}
  - {name: kf_sigma_0.2_seed_2, noise: {position_std_m: 0.2, estimator: odometry_kalman}, seed: 2}
  - {name: kf_sigma_0.2_seed_3, noise: {position_std_m: 0.2, estimator: odometry_kalman}, seed: 3}
  - {name: kf_sigma_0.2_seed_4, noise: {position_std_m: 0.2, estimator: odometry_kalman}, seed: 4}
  - {name: kf_sigma_0.2_seed_5, noise: {position_std_m: 0.2, estimator: odometry_kalman}, seed: 5}
  - {name: kf_sigma_0.3_seed_1, noise: {position_std_m: 0.3, estimator: odometry_kalman}, seed: 1}
  - {name: kf_sigma_0.3_seed_2, noise: {position_std_m: 0.3, estimator: odometry_kalman}, seed: 2}
  - {name: kf_sigma_0.3_seed_3, noise: {position_std_m: 0.3, estimator: odometry_kalman}, seed: 3}
  - {name: kf_sigma_0.3_seed_4, noise: {position_std_m: 0.3, estimator: odometry_kalman}, seed: 4}
  - {name: kf_sigma_0.3_seed_5, noise: {position_std_m: 0.3, estimator: odometry_kalman}, seed: 5}
  - {name: kf_sigma_0.4_seed_1, noise: {position_std_m: 0.4, estimator: odometry_kalman}, seed: 1}
  - {name: kf_sigma_0.4_seed_2, noise: {position_std_m: 0.4, estimator: odometry_kalman}, seed: 2}
  - {name: kf_sigma_0.4_seed_3, noise: {position_std_m: 0.4, estimator: odometry_kalman}, seed: 3}
  - {name: kf_sigma_0.4_seed_4, noise: {position_std_m: 0.4, estimator: odometry_kalman}, seed: 4}
  - {name: kf_sigma_0.4_seed_5, noise: {position_std_m: 0.4, estimator: odometry_kalman}, seed: 5}
