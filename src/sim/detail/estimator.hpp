// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#pragma once

// The odometry Kalman filter of a run (EstimatorKind::kOdometryKalman): a scalar Kalman filter
// per axis that dead-reckons X, Y from odometry and corrects with the noisy positions.

#include <random>

#include "truckmpc/common/types.hpp"

namespace truckmpc::sim::detail {

class OdometryKalman {
 public:
  /// position_std_m: the measurement noise; odometry_std_mps: the odometry's speed noise per
  /// axis; dt_s: the control period.
  OdometryKalman(double position_std_m, double odometry_std_mps, double dt_s) noexcept;
  /// Replaces z_meas's X, Y (the noisy positions) by the estimate, from the true state z (whose
  /// v_x, v_y and heading the odometry measures with noise drawn from rng).
  void update(const State& z, State& z_meas, std::mt19937_64& rng,
              std::normal_distribution<double>& noise) noexcept;

 private:
  double r_meas_, odo_std_, dt_;
  bool started_ = false;
  double est_x_ = 0.0, est_y_ = 0.0, var_ = 0.0, vx_prev_ = 0.0, vy_prev_ = 0.0;
};

}  // namespace truckmpc::sim::detail
