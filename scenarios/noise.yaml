# truckmpc scenario (schema: docs/scenarios.md). Thesis reference: section 6.2, table 6.3, figure 6.9.
name: noise
description: >-
  White Gaussian noise of sigma = 0.1 ... 0.5 m on the measured X and Y, five seeds each, on a
  straight road at 10 m/s. Three estimators between the sensors and the controller: none (the
  thesis: the controller sees the noisy positions; sigma 0.5 is beyond the thesis), the odometry
  Kalman filter (kf_: true heading and speeds, odometry noise 0.05 m/s), the kinematic EKF (ekf_:
  10 Hz GNSS, 100 Hz wheel speed with a 1 % scale error and a gyro with a drifting 5 mrad/s
  bias; docs/estimator.md); ekf_heading_: the kinematic EKF with a dual-antenna GNSS heading of
  0.005 rad (0.3 degrees, a 1.5 m baseline) as well; ekfdyn_: the dynamic EKF (estimator:
  ekf_dynamic, the default whenever a run has noise: the same sensors, v_y and r as states of
  the controller's single-track model, the gyro as a measurement).
plants: [four_wheel]
duration_s: 30
controller:
  # The thesis' soft heading bound (eq. 3.22; the default bounds the course error instead).
  soft_bound_course: false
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
  - {name: sigma_0.5_seed_1, noise: {position_std_m: 0.5, estimator: none}, seed: 1}
  - {name: sigma_0.5_seed_2, noise: {position_std_m: 0.5, estimator: none}, seed: 2}
  - {name: sigma_0.5_seed_3, noise: {position_std_m: 0.5, estimator: none}, seed: 3}
  - {name: sigma_0.5_seed_4, noise: {position_std_m: 0.5, estimator: none}, seed: 4}
  - {name: sigma_0.5_seed_5, noise: {position_std_m: 0.5, estimator: none}, seed: 5}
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
  - {name: kf_sigma_0.5_seed_1, noise: {position_std_m: 0.5, estimator: odometry_kalman}, seed: 1}
  - {name: kf_sigma_0.5_seed_2, noise: {position_std_m: 0.5, estimator: odometry_kalman}, seed: 2}
  - {name: kf_sigma_0.5_seed_3, noise: {position_std_m: 0.5, estimator: odometry_kalman}, seed: 3}
  - {name: kf_sigma_0.5_seed_4, noise: {position_std_m: 0.5, estimator: odometry_kalman}, seed: 4}
  - {name: kf_sigma_0.5_seed_5, noise: {position_std_m: 0.5, estimator: odometry_kalman}, seed: 5}
  - {name: ekf_sigma_0.1_seed_1, noise: {position_std_m: 0.1, estimator: ekf}, seed: 1}
  - {name: ekf_sigma_0.1_seed_2, noise: {position_std_m: 0.1, estimator: ekf}, seed: 2}
  - {name: ekf_sigma_0.1_seed_3, noise: {position_std_m: 0.1, estimator: ekf}, seed: 3}
  - {name: ekf_sigma_0.1_seed_4, noise: {position_std_m: 0.1, estimator: ekf}, seed: 4}
  - {name: ekf_sigma_0.1_seed_5, noise: {position_std_m: 0.1, estimator: ekf}, seed: 5}
  - {name: ekf_sigma_0.2_seed_1, noise: {position_std_m: 0.2, estimator: ekf}, seed: 1}
  - {name: ekf_sigma_0.2_seed_2, noise: {position_std_m: 0.2, estimator: ekf}, seed: 2}
  - {name: ekf_sigma_0.2_seed_3, noise: {position_std_m: 0.2, estimator: ekf}, seed: 3}
  - {name: ekf_sigma_0.2_seed_4, noise: {position_std_m: 0.2, estimator: ekf}, seed: 4}
  - {name: ekf_sigma_0.2_seed_5, noise: {position_std_m: 0.2, estimator: ekf}, seed: 5}
  - {name: ekf_sigma_0.3_seed_1, noise: {position_std_m: 0.3, estimator: ekf}, seed: 1}
  - {name: ekf_sigma_0.3_seed_2, noise: {position_std_m: 0.3, estimator: ekf}, seed: 2}
  - {name: ekf_sigma_0.3_seed_3, noise: {position_std_m: 0.3, estimator: ekf}, seed: 3}
  - {name: ekf_sigma_0.3_seed_4, noise: {position_std_m: 0.3, estimator: ekf}, seed: 4}
  - {name: ekf_sigma_0.3_seed_5, noise: {position_std_m: 0.3, estimator: ekf}, seed: 5}
  - {name: ekf_sigma_0.4_seed_1, noise: {position_std_m: 0.4, estimator: ekf}, seed: 1}
  - {name: ekf_sigma_0.4_seed_2, noise: {position_std_m: 0.4, estimator: ekf}, seed: 2}
  - {name: ekf_sigma_0.4_seed_3, noise: {position_std_m: 0.4, estimator: ekf}, seed: 3}
  - {name: ekf_sigma_0.4_seed_4, noise: {position_std_m: 0.4, estimator: ekf}, seed: 4}
  - {name: ekf_sigma_0.4_seed_5, noise: {position_std_m: 0.4, estimator: ekf}, seed: 5}
  - {name: ekf_sigma_0.5_seed_1, noise: {position_std_m: 0.5, estimator: ekf}, seed: 1}
  - {name: ekf_sigma_0.5_seed_2, noise: {position_std_m: 0.5, estimator: ekf}, seed: 2}
  - {name: ekf_sigma_0.5_seed_3, noise: {position_std_m: 0.5, estimator: ekf}, seed: 3}
  - {name: ekf_sigma_0.5_seed_4, noise: {position_std_m: 0.5, estimator: ekf}, seed: 4}
  - {name: ekf_sigma_0.5_seed_5, noise: {position_std_m: 0.5, estimator: ekf}, seed: 5}
  - {name: ekf_heading_sigma_0.5_seed_1, noise: {position_std_m: 0.5, estimator: ekf}, sensors: {gnss_heading_std_rad: 0.005}, seed: 1}
  - {name: ekf_heading_sigma_0.5_seed_2, noise: {position_std_m: 0.5, estimator: ekf}, sensors: {gnss_heading_std_rad: 0.005}, seed: 2}
  - {name: ekf_heading_sigma_0.5_seed_3, noise: {position_std_m: 0.5, estimator: ekf}, sensors: {gnss_heading_std_rad: 0.005}, seed: 3}
  - {name: ekf_heading_sigma_0.5_seed_4, noise: {position_std_m: 0.5, estimator: ekf}, sensors: {gnss_heading_std_rad: 0.005}, seed: 4}
  - {name: ekf_heading_sigma_0.5_seed_5, noise: {position_std_m: 0.5, estimator: ekf}, sensors: {gnss_heading_std_rad: 0.005}, seed: 5}
  - {name: ekfdyn_sigma_0.1_seed_1, noise: {position_std_m: 0.1, estimator: ekf_dynamic}, seed: 1}
  - {name: ekfdyn_sigma_0.1_seed_2, noise: {position_std_m: 0.1, estimator: ekf_dynamic}, seed: 2}
  - {name: ekfdyn_sigma_0.1_seed_3, noise: {position_std_m: 0.1, estimator: ekf_dynamic}, seed: 3}
  - {name: ekfdyn_sigma_0.1_seed_4, noise: {position_std_m: 0.1, estimator: ekf_dynamic}, seed: 4}
  - {name: ekfdyn_sigma_0.1_seed_5, noise: {position_std_m: 0.1, estimator: ekf_dynamic}, seed: 5}
  - {name: ekfdyn_sigma_0.2_seed_1, noise: {position_std_m: 0.2, estimator: ekf_dynamic}, seed: 1}
  - {name: ekfdyn_sigma_0.2_seed_2, noise: {position_std_m: 0.2, estimator: ekf_dynamic}, seed: 2}
  - {name: ekfdyn_sigma_0.2_seed_3, noise: {position_std_m: 0.2, estimator: ekf_dynamic}, seed: 3}
  - {name: ekfdyn_sigma_0.2_seed_4, noise: {position_std_m: 0.2, estimator: ekf_dynamic}, seed: 4}
  - {name: ekfdyn_sigma_0.2_seed_5, noise: {position_std_m: 0.2, estimator: ekf_dynamic}, seed: 5}
  - {name: ekfdyn_sigma_0.3_seed_1, noise: {position_std_m: 0.3, estimator: ekf_dynamic}, seed: 1}
  - {name: ekfdyn_sigma_0.3_seed_2, noise: {position_std_m: 0.3, estimator: ekf_dynamic}, seed: 2}
  - {name: ekfdyn_sigma_0.3_seed_3, noise: {position_std_m: 0.3, estimator: ekf_dynamic}, seed: 3}
  - {name: ekfdyn_sigma_0.3_seed_4, noise: {position_std_m: 0.3, estimator: ekf_dynamic}, seed: 4}
  - {name: ekfdyn_sigma_0.3_seed_5, noise: {position_std_m: 0.3, estimator: ekf_dynamic}, seed: 5}
  - {name: ekfdyn_sigma_0.4_seed_1, noise: {position_std_m: 0.4, estimator: ekf_dynamic}, seed: 1}
  - {name: ekfdyn_sigma_0.4_seed_2, noise: {position_std_m: 0.4, estimator: ekf_dynamic}, seed: 2}
  - {name: ekfdyn_sigma_0.4_seed_3, noise: {position_std_m: 0.4, estimator: ekf_dynamic}, seed: 3}
  - {name: ekfdyn_sigma_0.4_seed_4, noise: {position_std_m: 0.4, estimator: ekf_dynamic}, seed: 4}
  - {name: ekfdyn_sigma_0.4_seed_5, noise: {position_std_m: 0.4, estimator: ekf_dynamic}, seed: 5}
  - {name: ekfdyn_sigma_0.5_seed_1, noise: {position_std_m: 0.5, estimator: ekf_dynamic}, seed: 1}
  - {name: ekfdyn_sigma_0.5_seed_2, noise: {position_std_m: 0.5, estimator: ekf_dynamic}, seed: 2}
  - {name: ekfdyn_sigma_0.5_seed_3, noise: {position_std_m: 0.5, estimator: ekf_dynamic}, seed: 3}
  - {name: ekfdyn_sigma_0.5_seed_4, noise: {position_std_m: 0.5, estimator: ekf_dynamic}, seed: 4}
  - {name: ekfdyn_sigma_0.5_seed_5, noise: {position_std_m: 0.5, estimator: ekf_dynamic}, seed: 5}
