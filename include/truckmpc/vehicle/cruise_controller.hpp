// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#pragma once

/// @file
/// The PI cruise controller of the four-wheel plant (thesis section 2.3.1, figures 2.3, 2.4).

#include "truckmpc/vehicle/vehicle_params.hpp"

namespace truckmpc::vehicle {

/// Pedal positions, each in [0, 1]; at most one of them is non-zero.
struct Pedals {
  double throttle = 0.0;  ///< t_p [-]
  double brake = 0.0;     ///< b_p [-]
};

/// PI controller on the speed error e = v_ref - v:
///   u = kp e + I,  I' = ki e  (integrated by forward Euler),
/// u > 0 is throttle, u < 0 brake, each clamped to [0, 1]. Anti-windup by conditional
/// integration: the integral is frozen while u is saturated and e drives it further into
/// saturation, and it is always bounded to |I| <= max_integral.
class CruiseController {
 public:
  explicit CruiseController(const CruiseControlParams& params) noexcept : params_(params) {}

  /// One controller update over dt_s [s] with reference v_ref_mps and measured speed v_mps [m/s].
  Pedals update(double v_ref_mps, double v_mps, double dt_s) noexcept;
  /// Sets the integral state I [-] (clamped to +-max_integral), e.g. to the steady pedal.
  void reset(double integral = 0.0) noexcept;

  /// The integral state I [-].
  double integral() const { return integral_; }
  /// The last unsaturated pedal command u [-].
  double command() const { return command_; }
  const CruiseControlParams& params() const { return params_; }

 private:
  CruiseControlParams params_;
  double integral_ = 0.0;
  double command_ = 0.0;
};

}  // namespace truckmpc::vehicle
