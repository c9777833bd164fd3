// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#include "truckmpc/vehicle/cruise_controller.hpp"

namespace truckmpc::vehicle {

namespace {
double clampAbs(double x, double bound) noexcept {
  return x > bound ? bound : (x < -bound ? -bound : x);
}
}  // namespace

void CruiseController::reset(double integral) noexcept {
  integral_ = clampAbs(integral, params_.max_integral);
  command_ = integral_;
}

Pedals CruiseController::update(double v_ref_mps, double v_mps, double dt_s) noexcept {
  // A non-finite error (a NaN reference) commands nothing rather than poisoning the integral.
  double e = v_ref_mps - v_mps;
  if (e != e) e = 0.0;
  double u = params_.kp_per_mps * e + integral_;
  const bool saturated_up = u >= 1.0 && e > 0.0;
  const bool saturated_down = u <= -1.0 && e < 0.0;
  if (!saturated_up && !saturated_down) {
    integral_ = clampAbs(integral_ + params_.ki_per_m * e * dt_s, params_.max_integral);
    u = params_.kp_per_mps * e + integral_;
  }
  command_ = u;
  Pedals p;
  if (u > 0.0) {
    p.throttle = u < 1.0 ? u : 1.0;
  } else if (u < 0.0) {
    p.brake = -u < 1.0 ? -u : 1.0;
  }
  return p;
}

}  // namespace truckmpc::vehicle
