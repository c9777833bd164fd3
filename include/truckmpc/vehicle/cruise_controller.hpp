// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#pragma once

/// @file
/// The PI cruise controller of the four-wheel plant (thesis section 2.3.1, figures 2.3, 2.4),
/// with stop-and-hold, an optional set-point ramp and an optional feedforward pedal.

#include "truckmpc/vehicle/vehicle_params.hpp"

namespace truckmpc::vehicle {

/// Pedal positions, each in [0, 1]; at most one of them is non-zero.
struct Pedals {
  double throttle = 0.0;  ///< t_p [-]
  double brake = 0.0;     ///< b_p [-]
};

/// PI controller on the speed error e = r - v:
///   u = u_ff + kp e + I,  I' = ki e  (integrated by forward Euler),
/// u > 0 is throttle, u < 0 brake, each clamped to [0, 1]. Anti-windup by conditional
/// integration: the integral is frozen while u is saturated and e drives it further into
/// saturation, and it is always bounded to |I| <= max_integral. Values below the smallest
/// normal double (denormals) in the integral and the pedals are flushed to 0.
///
/// The tracked reference r is v_ref itself (the thesis), or with max_accel_mps2 /
/// max_decel_mps2 > 0 a set-point ramp: r moves towards v_ref by at most max_accel dt up and
/// max_decel dt down per update, starting from the measured speed at the first update after
/// reset() or after a hold. Feedforward u_ff: a pedal from the caller (e.g. the throttle that
/// balances the driving resistance, plus the mass times referenceRate() of the ramp), so the PI
/// only corrects the model error; 0 in the three-argument update().
///
/// Stop and hold: with a stop command v_ref <= stop_reference_mps and the measured speed
/// v < hold_speed_mps (also when rolling backwards), the pedals are {0, hold_brake} (the brake
/// rising to it from the last command's at hold_brake_rate_per_s), the
/// integral is reset to 0 and the ramp restarts: the truck comes to rest and stays there with no
/// creep and no integral winding up against the brake. Off with hold_brake = 0 or
/// hold_speed_mps = 0.
///
/// With the ramp off and no feedforward (the defaults), update() is the thesis PI exactly, bit
/// for bit, everywhere outside the stop-and-hold region (and the denormal flush).
class CruiseController {
 public:
  explicit CruiseController(const CruiseControlParams& params) noexcept : params_(params) {}

  /// One controller update over dt_s [s] with reference v_ref_mps and measured speed v_mps [m/s].
  Pedals update(double v_ref_mps, double v_mps, double dt_s) noexcept {
    return update(v_ref_mps, v_mps, dt_s, 0.0);
  }
  /// As above, with a feedforward pedal u_ff [-] (> 0 throttle, < 0 brake; NaN counts as 0)
  /// added to the PI command before saturation.
  Pedals update(double v_ref_mps, double v_mps, double dt_s, double feedforward_pedal) noexcept;
  /// Sets the integral state I [-] (clamped to +-max_integral), e.g. to the steady pedal, and
  /// restarts the set-point ramp from the measured speed of the next update.
  void reset(double integral = 0.0) noexcept;

  /// The integral state I [-].
  double integral() const { return integral_; }
  /// The last unsaturated pedal command u [-].
  double command() const { return command_; }
  /// The reference r tracked by the last update: v_ref, or the ramp [m/s].
  double reference() const { return reference_; }
  /// Rate of r over the last update; 0 without a ramp, for a caller's feedforward of the
  /// acceleration (one update old when the caller uses it) [m/s^2].
  double referenceRate() const { return reference_rate_; }
  /// The last update held the truck at rest (stop and hold).
  bool holding() const { return holding_; }
  const CruiseControlParams& params() const { return params_; }

 private:
  // The reference r for this update: v_ref or the next ramp value.
  double rampedReference(double v_ref_mps, double v_mps, double dt_s) noexcept;

  CruiseControlParams params_;
  double integral_ = 0.0;
  double command_ = 0.0;
  double reference_ = 0.0;
  double reference_rate_ = 0.0;
  double ramp_ = 0.0;  // ramp state r [m/s]
  bool ramp_started_ = false;
  bool holding_ = false;
};

}  // namespace truckmpc::vehicle
