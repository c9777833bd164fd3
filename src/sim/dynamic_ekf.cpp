// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// The dynamic EKF of truckmpc/sim/estimator.hpp (docs/estimator.md, "The dynamic EKF"): the
// single-track lateral dynamics of the controller's prediction model as the process model, the
// gyro as a measurement.
#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

#include "sim/detail/kalman_update.hpp"
#include "truckmpc/common/validation.hpp"
#include "truckmpc/sim/estimator.hpp"

namespace truckmpc::sim {

namespace {

// The filter integrates psi with the yaw rate (the gyro measures r), whatever the controller's
// heading mode.
vehicle::BicycleOptions yawRateHeading(vehicle::BicycleOptions o) {
  o.heading = vehicle::HeadingMode::kYawRateState;
  return o;
}

constexpr int kMaxSubSteps = 64;

}  // namespace

void DynamicEkfSettings::validate() const {
  base.validate();
  const char* o = "dynamic EKF setting";
  requireRange(o, "lateral_speed_std_mps_sqrt_s", lateral_speed_std_mps_sqrt_s, 0.0, 100.0);
  requireRange(o, "yaw_rate_std_rad_s_sqrt_s", yaw_rate_std_rad_s_sqrt_s, 0.0, 10.0);
  requireRange(o, "lateral_speed_prior_std_mps", lateral_speed_prior_std_mps, 0.0, 10.0);
  requireRange(o, "max_step_stiffness", max_step_stiffness, 0.0, 1.0, true);
}

DynamicEkf::DynamicEkf(const vehicle::BicycleModel& model, const DynamicEkfSettings& settings)
    : model_(model.params(), yawRateHeading(model.options())), s_(settings) {
  s_.validate();
  gate2_ = detail::chiSquare2Quantile(s_.base.gate_probability);
  gate1_ = detail::chiSquare1Quantile(s_.base.gate_probability);
  pos_stats_.dim = 2;
  head_stats_.dim = 1;
  gyro_stats_.dim = 1;
}

bool DynamicEkf::initialise(double x_m, double y_m, double heading_rad,
                            double heading_std_rad) noexcept {
  if (!std::isfinite(x_m) || !std::isfinite(y_m) || !std::isfinite(heading_rad) ||
      !std::isfinite(heading_std_rad)) {
    return false;
  }
  const auto& b = s_.base;
  const double r = last_g_;  // the bias at 0
  x_ << x_m, y_m, wrapAngle(heading_rad), model_.params().chassis.lr_m * r, r, 0.0, 1.0;
  const double sp2 = b.gnss_position_std_m * b.gnss_position_std_m;
  const double sb2 = b.gyro_bias_prior_std_rad_s * b.gyro_bias_prior_std_rad_s;
  p_.setZero();
  p_.diagonal() << sp2, sp2, heading_std_rad * heading_std_rad,
      s_.lateral_speed_prior_std_mps * s_.lateral_speed_prior_std_mps,
      b.gyro_std_rad_s * b.gyro_std_rad_s + sb2, sb2,
      b.wheel_gain_prior_std * b.wheel_gain_prior_std;
  p_(kEr, kEbias) = p_(kEbias, kEr) = -sb2;  // r = g - b
  initialised_ = true;
  return true;
}

void DynamicEkf::continuous(const Vector& x, double w, double steer, Vector& xdot, Matrix& a,
                            Vector& dw) const noexcept {
  const double c = x[kEgain];
  State z;
  z << x[kEx], x[kEy], x[kEpsi], c * w, x[kEvy], x[kEr];
  const Input u(0.0, steer);
  const State f = model_.derivative(z, u);
  StateMatrix am;
  InputMatrix bm;
  model_.jacobians(z, u, am, bm);
  xdot.setZero();
  xdot[kEx] = f[kX];
  xdot[kEy] = f[kY];
  xdot[kEpsi] = x[kEr];
  xdot[kEvy] = f[kVy];
  xdot[kEr] = f[kYawRate];
  a.setZero();
  dw.setZero();
  // Rows X, Y, v_y, r of the bicycle model; v_x = c w enters through the gain and the input.
  const int rows[] = {kX, kY, kVy, kYawRate};
  const int mine[] = {kEx, kEy, kEvy, kEr};
  for (int i = 0; i < 4; ++i) {
    a(mine[i], kEpsi) = am(rows[i], kPsi);
    a(mine[i], kEvy) = am(rows[i], kVy);
    a(mine[i], kEr) = am(rows[i], kYawRate);
    a(mine[i], kEgain) = am(rows[i], kVx) * w;
    dw[mine[i]] = am(rows[i], kVx) * c;
  }
  a(kEpsi, kEr) = 1.0;
}

int DynamicEkf::subSteps(const Vector& x, double w, double steer, double dt) const noexcept {
  Vector xdot, dw;
  Matrix a;
  continuous(x, w, steer, xdot, a, dw);
  const double stiff = dt * std::max(std::abs(a(kEvy, kEvy)) + std::abs(a(kEvy, kEr)),
                                     std::abs(a(kEr, kEvy)) + std::abs(a(kEr, kEr)));
  if (!std::isfinite(stiff)) return 1;
  return std::clamp(static_cast<int>(std::ceil(stiff / s_.max_step_stiffness)), 1, kMaxSubSteps);
}

DynamicEkf::Vector DynamicEkf::transition(const Vector& x, double w, double steer, double dt_s,
                                          Matrix& f, Vector& l) const noexcept {
  Matrix q;
  return propagate(x, w, steer, dt_s, f, l, q);
}

DynamicEkf::Vector DynamicEkf::propagate(const Vector& x, double w, double steer, double dt_s,
                                         Matrix& f, Vector& l, Matrix& q) const noexcept {
  const auto& b = s_.base;
  Vector qc;  // continuous white noise intensities
  qc << b.model_position_std_m_sqrt_s * b.model_position_std_m_sqrt_s,
      b.model_position_std_m_sqrt_s * b.model_position_std_m_sqrt_s, 0.0,
      s_.lateral_speed_std_mps_sqrt_s * s_.lateral_speed_std_mps_sqrt_s,
      s_.yaw_rate_std_rad_s_sqrt_s * s_.yaw_rate_std_rad_s_sqrt_s,
      b.gyro_bias_walk_rad_s_sqrt_s * b.gyro_bias_walk_rad_s_sqrt_s,
      b.wheel_gain_walk_sqrt_s * b.wheel_gain_walk_sqrt_s;
  const int n = subSteps(x, w, steer, dt_s);
  const double h = dt_s / n;
  f.setIdentity();
  l.setZero();
  q.setZero();
  Vector xi = x, xdot, dw;
  Matrix a;
  for (int i = 0; i < n; ++i) {
    continuous(xi, w, steer, xdot, a, dw);
    const Matrix fi = Matrix::Identity() + h * a;
    f = fi * f;
    l = fi * l + h * dw;
    q = fi * q * fi.transpose();
    q.diagonal() += h * qc;
    xi += h * xdot;
  }
  xi[kEpsi] = wrapAngle(xi[kEpsi]);
  return xi;
}

void DynamicEkf::predict(double wheel_speed_mps, double steer_rad, double dt_s) noexcept {
  if (std::isfinite(wheel_speed_mps)) {
    last_w_ = wheel_speed_mps;
  } else {
    ++skipped_odometry_;
  }
  if (std::isfinite(steer_rad)) {
    last_steer_ = steer_rad;
  } else {
    ++skipped_odometry_;
  }
  if (!initialised_ || !std::isfinite(dt_s) || dt_s <= 0.0) return;
  Matrix f, q;
  Vector l;
  x_ = propagate(x_, last_w_, last_steer_, dt_s, f, l, q);
  const double sw2 = s_.base.wheel_speed_std_mps * s_.base.wheel_speed_std_mps;
  p_ = f * p_ * f.transpose() + sw2 * l * l.transpose() + q;
  p_ = 0.5 * (p_ + p_.transpose());
}

UpdateOutcome DynamicEkf::updateGyro(double gyro_rad_s) noexcept {
  if (!std::isfinite(gyro_rad_s)) {
    ++gyro_stats_.skipped_nonfinite;
    ++skipped_odometry_;
    return UpdateOutcome::kSkippedNonFinite;
  }
  last_g_ = gyro_rad_s;
  if (!initialised_) return UpdateOutcome::kInitialised;
  Eigen::Matrix<double, 1, 1> nu;
  nu[0] = gyro_rad_s - x_[kEr] - x_[kEbias];
  Eigen::Matrix<double, 1, kN> h = Eigen::Matrix<double, 1, kN>::Zero();
  h(0, kEr) = 1.0;
  h(0, kEbias) = 1.0;
  Eigen::Matrix<double, 1, 1> r;
  r(0, 0) = s_.base.gyro_std_rad_s * s_.base.gyro_std_rad_s;
  return detail::gatedUpdate<kN, 1>(
      x_, p_, nu, h, r, kEpsi,
      {gate1_, s_.base.max_consecutive_rejections, gyro_stats_, gyro_rejections_, last_nis_}, [&] {
        // The gyro has disagreed for too long: the yaw rate from it, r = g - b with the bias
        // kept, so that r's covariances are the bias's with the opposite sign (plus the gyro's
        // noise).
        x_[kEr] = gyro_rad_s - x_[kEbias];
        p_.row(kEr) = -p_.row(kEbias);
        p_.col(kEr) = -p_.col(kEbias);
        p_(kEr, kEr) = r(0, 0) + p_(kEbias, kEbias);
      });
}

UpdateOutcome DynamicEkf::updatePosition(double x_m, double y_m) noexcept {
  return detail::positionUpdate<kEx, kEy, kEpsi>(
      x_, p_, x_m, y_m, s_.base.gnss_position_std_m,
      {gate2_, s_.base.max_consecutive_rejections, pos_stats_, pos_rejections_, last_nis_});
}

UpdateOutcome DynamicEkf::updateHeading(double heading_rad) noexcept {
  return detail::headingUpdate<kEpsi>(
      x_, p_, heading_rad, s_.base.gnss_heading_std_rad,
      {gate1_, s_.base.max_consecutive_rejections, head_stats_, head_rejections_, last_nis_});
}

State DynamicEkf::vehicleState() const noexcept {
  State z;
  z << x_[kEx], x_[kEy], x_[kEpsi], x_[kEgain] * last_w_, x_[kEvy], x_[kEr];
  return z;
}

}  // namespace truckmpc::sim
