// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// The simulated sensors and the EKF of truckmpc/sim/estimator.hpp (docs/estimator.md).
#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Dense>

#include "sim/detail/kalman_update.hpp"
#include "truckmpc/common/validation.hpp"
#include "truckmpc/sim/estimator.hpp"

namespace truckmpc::sim {

namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

}  // namespace

void SensorSpec::validate() const {
  const char* o = "sensors";
  requireRange(o, "sensors.gnss_rate_hz", gnss_rate_hz, 0.0, 1000.0, true);
  requireRange(o, "sensors.gnss_heading_std_rad", gnss_heading_std_rad, 0.0, 1.0);
  requireRange(o, "sensors.imu_rate_hz", imu_rate_hz, 0.0, 1000.0, true);
  requireRange(o, "sensors.wheel_speed_std_mps", wheel_speed_std_mps, 0.0, 5.0);
  requireRange(o, "sensors.wheel_speed_scale_error", wheel_speed_scale_error, -0.2, 0.2);
  requireRange(o, "sensors.gyro_std_rad_s", gyro_std_rad_s, 0.0, 1.0);
  requireRange(o, "sensors.gyro_bias_rad_s", gyro_bias_rad_s, -0.2, 0.2);
  requireRange(o, "sensors.gyro_bias_walk_rad_s_sqrt_s", gyro_bias_walk_rad_s_sqrt_s, 0.0, 0.1);
  requireRange(o, "sensors.map_heading_std_rad", map_heading_std_rad, 0.0, 1.0, true);
  requireRange(o, "sensors.model_position_std_m_sqrt_s", model_position_std_m_sqrt_s, 0.0, 10.0);
  requireRange(o, "sensors.model_lateral_speed_std_mps_sqrt_s", model_lateral_speed_std_mps_sqrt_s,
               0.0, 100.0);
  requireRange(o, "sensors.model_yaw_rate_std_rad_s_sqrt_s", model_yaw_rate_std_rad_s_sqrt_s, 0.0,
               10.0);
}

SimulatedSensors::SimulatedSensors(const SensorSpec& spec, double position_std_m,
                                   std::uint64_t seed) noexcept
    : spec_(spec), position_std_m_(position_std_m), bias_(spec.gyro_bias_rad_s), rng_(seed) {}

OdometrySample SimulatedSensors::odometry(const State& truth, double dt_s) noexcept {
  bias_ += spec_.gyro_bias_walk_rad_s_sqrt_s * std::sqrt(std::max(dt_s, 0.0)) * normal_(rng_);
  OdometrySample o;
  o.wheel_speed_mps = (1.0 + spec_.wheel_speed_scale_error) * truth[kVx] +
                      spec_.wheel_speed_std_mps * normal_(rng_);
  o.gyro_rad_s = truth[kYawRate] + bias_ + spec_.gyro_std_rad_s * normal_(rng_);
  return o;
}

GnssFix SimulatedSensors::gnss(const State& truth) noexcept {
  GnssFix f;
  f.x_m = truth[kX] + position_std_m_ * normal_(rng_);
  f.y_m = truth[kY] + position_std_m_ * normal_(rng_);
  if (spec_.gnss_heading_std_rad > 0.0) {
    f.heading_rad = wrapAngle(truth[kPsi] + spec_.gnss_heading_std_rad * normal_(rng_));
  }
  return f;
}

void EkfSettings::validate() const {
  const char* o = "EKF setting";
  requireRange(o, "gnss_position_std_m", gnss_position_std_m, 0.0, 10.0, true);
  requireRange(o, "gnss_heading_std_rad", gnss_heading_std_rad, 0.0, 1.0);
  requireRange(o, "wheel_speed_std_mps", wheel_speed_std_mps, 0.0, 5.0);
  requireRange(o, "gyro_std_rad_s", gyro_std_rad_s, 0.0, 1.0);
  requireRange(o, "gyro_bias_walk_rad_s_sqrt_s", gyro_bias_walk_rad_s_sqrt_s, 0.0, 0.1);
  requireRange(o, "gyro_bias_prior_std_rad_s", gyro_bias_prior_std_rad_s, 0.0, 1.0);
  requireRange(o, "wheel_gain_prior_std", wheel_gain_prior_std, 0.0, 0.5);
  requireRange(o, "wheel_gain_walk_sqrt_s", wheel_gain_walk_sqrt_s, 0.0, 0.1);
  requireRange(o, "model_position_std_m_sqrt_s", model_position_std_m_sqrt_s, 0.0, 10.0);
  requireRange(o, "lr_m", lr_m, 0.0, 20.0);
  requireSetting(
      std::isfinite(gate_probability) && gate_probability > 0.5 && gate_probability < 1.0 - 1e-12,
      o, "gate_probability", gate_probability, "(0.5, 1)");
  requireSetting(max_consecutive_rejections >= 1 && max_consecutive_rejections <= 1000, o,
                 "max_consecutive_rejections", max_consecutive_rejections, "[1, 1000]");
}

double InnovationStats::nisMean() const noexcept {
  return accepted > 0 ? nis_sum / accepted : kNan;
}
double InnovationStats::mean(int i) const noexcept {
  return accepted > 0 && i < dim ? sum[i] / accepted : kNan;
}
double InnovationStats::stddev(int i) const noexcept {
  if (accepted < 2 || i >= dim) return kNan;
  const double m = sum[i] / accepted;
  return std::sqrt(std::max(0.0, (sum_sq[i] - accepted * m * m) / (accepted - 1)));
}

const char* toString(UpdateOutcome o) noexcept {
  switch (o) {
    case UpdateOutcome::kAccepted:
      return "accepted";
    case UpdateOutcome::kRejected:
      return "rejected";
    case UpdateOutcome::kSkippedNonFinite:
      return "skipped_nonfinite";
    case UpdateOutcome::kReset:
      return "reset";
    case UpdateOutcome::kInitialised:
      return "initialised";
  }
  return "?";
}

Ekf::Ekf(const EkfSettings& settings) : s_(settings) {
  s_.validate();
  gate2_ = detail::chiSquare2Quantile(s_.gate_probability);
  gate1_ = detail::chiSquare1Quantile(s_.gate_probability);
  pos_stats_.dim = 2;
  head_stats_.dim = 1;
}

bool Ekf::initialise(double x_m, double y_m, double heading_rad, double heading_std_rad) noexcept {
  if (!std::isfinite(x_m) || !std::isfinite(y_m) || !std::isfinite(heading_rad) ||
      !std::isfinite(heading_std_rad)) {
    return false;
  }
  x_ << x_m, y_m, wrapAngle(heading_rad), 0.0, 1.0;
  const double sp2 = s_.gnss_position_std_m * s_.gnss_position_std_m;
  p_.setZero();
  p_.diagonal() << sp2, sp2, heading_std_rad * heading_std_rad,
      s_.gyro_bias_prior_std_rad_s * s_.gyro_bias_prior_std_rad_s,
      s_.wheel_gain_prior_std * s_.wheel_gain_prior_std;
  initialised_ = true;
  return true;
}

void Ekf::predict(const OdometrySample& odo, double dt_s) noexcept {
  if (std::isfinite(odo.wheel_speed_mps)) {
    last_.wheel_speed_mps = odo.wheel_speed_mps;
  } else {
    ++skipped_odometry_;
  }
  if (std::isfinite(odo.gyro_rad_s)) {
    last_.gyro_rad_s = odo.gyro_rad_s;
  } else {
    ++skipped_odometry_;
  }
  if (!initialised_ || !std::isfinite(dt_s) || dt_s <= 0.0) return;
  const double w = last_.wheel_speed_mps, g = last_.gyro_rad_s, dt = dt_s;
  const double psi = x_[kEpsi], b = x_[kEbias], c = x_[kEgain], lr = s_.lr_m;
  const double r = g - b, v = c * w, vy = lr * r;
  const double pm = psi + 0.5 * r * dt;
  const double cm = std::cos(pm), sm = std::sin(pm);
  const double vx_g = v * cm - vy * sm, vy_g = v * sm + vy * cm;  // ground velocity
  // Derivatives of the ground velocity with respect to psi_m, r (through v_y and psi_m) and v.
  // d psi_m / d b = -dt / 2, d v_y / d b = -l_r, d v / d c = w.
  Matrix f = Matrix::Identity();
  f(kEx, kEpsi) = -dt * vy_g;
  f(kEy, kEpsi) = dt * vx_g;
  f(kEx, kEbias) = dt * (vy_g * 0.5 * dt + lr * sm);
  f(kEy, kEbias) = dt * (-vx_g * 0.5 * dt - lr * cm);
  f(kEx, kEgain) = dt * w * cm;
  f(kEy, kEgain) = dt * w * sm;
  f(kEpsi, kEbias) = -dt;
  // Input Jacobian for (w, g): g enters as r does with the opposite sign of b.
  Eigen::Matrix<double, kN, 2> l = Eigen::Matrix<double, kN, 2>::Zero();
  l(kEx, 0) = dt * c * cm;
  l(kEy, 0) = dt * c * sm;
  l(kEx, 1) = -f(kEx, kEbias);
  l(kEy, 1) = -f(kEy, kEbias);
  l(kEpsi, 1) = dt;
  const Eigen::Vector2d in_var(s_.wheel_speed_std_mps * s_.wheel_speed_std_mps,
                               s_.gyro_std_rad_s * s_.gyro_std_rad_s);
  Matrix q = l * in_var.asDiagonal() * l.transpose();
  const double qm = s_.model_position_std_m_sqrt_s * s_.model_position_std_m_sqrt_s * dt;
  q(kEx, kEx) += qm;
  q(kEy, kEy) += qm;
  q(kEbias, kEbias) += s_.gyro_bias_walk_rad_s_sqrt_s * s_.gyro_bias_walk_rad_s_sqrt_s * dt;
  q(kEgain, kEgain) += s_.wheel_gain_walk_sqrt_s * s_.wheel_gain_walk_sqrt_s * dt;

  x_[kEx] += dt * vx_g;
  x_[kEy] += dt * vy_g;
  x_[kEpsi] = wrapAngle(psi + r * dt);
  p_ = f * p_ * f.transpose() + q;
  p_ = 0.5 * (p_ + p_.transpose());
}

UpdateOutcome Ekf::updatePosition(double x_m, double y_m) noexcept {
  return detail::positionUpdate<kEx, kEy, kEpsi>(
      x_, p_, x_m, y_m, s_.gnss_position_std_m,
      {gate2_, s_.max_consecutive_rejections, pos_stats_, pos_rejections_, last_nis_});
}

UpdateOutcome Ekf::updateHeading(double heading_rad) noexcept {
  return detail::headingUpdate<kEpsi>(
      x_, p_, heading_rad, s_.gnss_heading_std_rad,
      {gate1_, s_.max_consecutive_rejections, head_stats_, head_rejections_, last_nis_});
}

State Ekf::vehicleState() const noexcept {
  State z;
  const double r = last_.gyro_rad_s - x_[kEbias];
  z << x_[kEx], x_[kEy], x_[kEpsi], x_[kEgain] * last_.wheel_speed_mps, s_.lr_m * r, r;
  return z;
}

}  // namespace truckmpc::sim
