// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#include "truckmpc/vehicle/cruise_controller.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace truckmpc::vehicle {

namespace {
double clampAbs(double x, double bound) noexcept {
  return x > bound ? bound : (x < -bound ? -bound : x);
}
// Denormals cost tens of cycles per operation on x86 and mean nothing physically.
double flushDenormal(double x) noexcept {
  return x != 0.0 && std::abs(x) < std::numeric_limits<double>::min() ? 0.0 : x;
}
}  // namespace

void CruiseController::reset(double integral) noexcept {
  integral_ = clampAbs(integral, params_.max_integral);
  command_ = integral_;
  reference_rate_ = 0.0;
  ramp_started_ = false;
  holding_ = false;
}

double CruiseController::rampedReference(double v_ref, double v, double dt) noexcept {
  const double up = params_.max_accel_mps2, down = params_.max_decel_mps2;
  reference_rate_ = 0.0;
  if (!(up > 0.0) && !(down > 0.0)) return v_ref;
  // A NaN reference commands nothing (e = 0 below) and leaves the ramp where it is.
  if (v_ref != v_ref) return v_ref;
  if (!ramp_started_) {
    ramp_ = std::isfinite(v) ? v : v_ref;
    ramp_started_ = true;
  }
  const double before = ramp_;
  double step = v_ref - ramp_;
  if (up > 0.0 && step > up * dt) step = up * dt;
  if (down > 0.0 && step < -down * dt) step = -down * dt;
  ramp_ += step;
  // An infinite v_ref in an unlimited direction would stick the ramp at infinity.
  if (!std::isfinite(ramp_)) ramp_ = std::isfinite(v_ref) ? v_ref : (std::isfinite(v) ? v : 0.0);
  if (dt > 0.0) reference_rate_ = (ramp_ - before) / dt;
  return ramp_;
}

Pedals CruiseController::update(double v_ref_mps, double v_mps, double dt_s,
                                double feedforward_pedal) noexcept {
  Pedals p;
  const double ff = feedforward_pedal == feedforward_pedal ? feedforward_pedal : 0.0;
  holding_ = params_.hold_brake > 0.0 && params_.hold_speed_mps > 0.0 &&
             v_ref_mps <= params_.stop_reference_mps && v_mps < params_.hold_speed_mps;
  if (holding_) {
    integral_ = 0.0;
    // The pedal rises from the last command's brake at hold_brake_rate_per_s (no jolt).
    double brake = params_.hold_brake;
    if (params_.hold_brake_rate_per_s > 0.0) {
      const double last_brake = command_ < 0.0 ? -command_ : 0.0;
      brake = std::min(brake, last_brake + params_.hold_brake_rate_per_s * std::max(dt_s, 0.0));
    }
    command_ = -brake;
    reference_ = v_ref_mps;
    reference_rate_ = 0.0;
    ramp_started_ = false;
    p.brake = brake;
    return p;
  }
  // A stop command never keeps the throttle of the cruising integral (which would leave the
  // truck creeping until it unwinds): it brakes in proportion to the speed down to the hold.
  if (params_.hold_brake > 0.0 && v_ref_mps <= params_.stop_reference_mps && integral_ > 0.0) {
    integral_ = 0.0;
  }
  reference_ = rampedReference(v_ref_mps, v_mps, dt_s);
  // A non-finite error (a NaN reference) commands nothing rather than poisoning the integral.
  double e = reference_ - v_mps;
  if (e != e) e = 0.0;
  // The feedforward is added only when present, so that without it u is bit-identical to the
  // thesis controller's (x + 0.0 would turn -0.0 into +0.0).
  double u = params_.kp_per_mps * e + integral_;
  if (ff != 0.0) u += ff;
  const bool saturated_up = u >= 1.0 && e > 0.0;
  const bool saturated_down = u <= -1.0 && e < 0.0;
  if (!saturated_up && !saturated_down) {
    integral_ =
        flushDenormal(clampAbs(integral_ + params_.ki_per_m * e * dt_s, params_.max_integral));
    u = params_.kp_per_mps * e + integral_;
    if (ff != 0.0) u += ff;
  }
  command_ = u;
  if (u > 0.0) {
    p.throttle = flushDenormal(u < 1.0 ? u : 1.0);
  } else if (u < 0.0) {
    p.brake = flushDenormal(-u < 1.0 ? -u : 1.0);
  }
  return p;
}

}  // namespace truckmpc::vehicle
