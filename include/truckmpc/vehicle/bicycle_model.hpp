// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#pragma once

/// @file
/// The dynamic bicycle model with linear tyres: the MPC's prediction model (thesis eq. 2.13,
/// 2.31, 5.1, 5.2) and the simple simulation plant.

#include "truckmpc/common/types.hpp"
#include "truckmpc/vehicle/vehicle_params.hpp"

namespace truckmpc::vehicle {

/// How the heading psi is integrated.
enum class HeadingMode {
  /// psi_dot = yaw-rate state (z[kYawRate]). Physically consistent; the default.
  kYawRateState,
  /// psi_dot = v_x tan(delta) / (l_f + l_r), as thesis eq. 2.13c writes it, while the yaw-rate
  /// state (2.13f) evolves but never feeds the heading. Kept to reproduce the thesis.
  kKinematic,
};

/// Time discretisation of the continuous model.
enum class Integrator {
  kEuler,  ///< forward Euler, as thesis eq. 5.2
  kRk4,    ///< classical fourth-order Runge-Kutta
};

const char* toString(HeadingMode m) noexcept;
const char* toString(Integrator i) noexcept;

/// Options of the bicycle model.
struct BicycleOptions {
  HeadingMode heading = HeadingMode::kYawRateState;
  Integrator integrator = Integrator::kEuler;
  /// Low-speed treatment: below `blend_low_mps` the lateral dynamics are those of the kinematic
  /// bicycle (v_y and the yaw rate relax to their kinematic values with time constant
  /// `kinematic_tau_s`); above `blend_high_mps` they are the dynamic model's; in between a C^1
  /// smoothstep blends the two. The slip angles are evaluated at max(v_x, blend_low_mps), so the
  /// model is finite at standstill and in reverse.
  double blend_low_mps = 1.0;    ///< [m/s]
  double blend_high_mps = 3.0;   ///< [m/s]
  double kinematic_tau_s = 0.1;  ///< [s]

  /// Throws std::invalid_argument naming the field when a value is out of range.
  void validate() const;
};

/// Tyre forces and slip angles of one evaluation (for diagnostics and tests).
struct BicycleForces {
  double alpha_front_rad = 0.0;       ///< front slip angle (eq. 2.7a) [rad]
  double alpha_rear_rad = 0.0;        ///< rear slip angle (eq. 2.7b) [rad]
  double lateral_front_n = 0.0;       ///< F_cf per wheel (eq. 2.6a) [N]
  double lateral_rear_n = 0.0;        ///< F_cr per wheel (eq. 2.6b) [N]
  double drive_force_n = 0.0;         ///< F_x = m a + F_r + F_a (eq. 5.1) [N]
  double air_drag_n = 0.0;            ///< F_a (eq. 2.12) [N]
  double rolling_resistance_n = 0.0;  ///< F_r (eq. 2.10) [N]
};

/// The dynamic bicycle model. Immutable parameters and pure functions (no scratch state).
class BicycleModel {
 public:
  BicycleModel(const VehicleParams& params, const BicycleOptions& options = {});

  /// Continuous dynamics z_dot = f(z, u).
  State derivative(const State& z, const Input& u) const noexcept;
  /// Analytic Jacobians A = df/dz, B = df/du at (z, u).
  void jacobians(const State& z, const Input& u, StateMatrix& A, InputMatrix& B) const noexcept;
  /// One discrete step z+ = F(z, u) over dt with the configured integrator.
  State step(const State& z, const Input& u, double dt_s) const noexcept;
  /// The discrete step and its Jacobians Ad = dF/dz, Bd = dF/du (exact for the integrator).
  State stepWithJacobians(const State& z, const Input& u, double dt_s, StateMatrix& Ad,
                          InputMatrix& Bd) const noexcept;
  /// Tyre and resistance forces at (z, u).
  BicycleForces forces(const State& z, const Input& u) const noexcept;

  /// Axle cornering stiffnesses (two wheels each) [N/rad].
  double axleStiffnessFront() const {
    return 2.0 * params_.chassis.cornering_stiffness_front_n_rad;
  }
  double axleStiffnessRear() const { return 2.0 * params_.chassis.cornering_stiffness_rear_n_rad; }
  /// Understeer gradient K_us = m/L (l_r/C_F - l_f/C_R) with axle stiffnesses [rad s^2/m];
  /// negative: the vehicle oversteers.
  double understeerGradient() const;
  /// Critical speed sqrt(L / -K_us) of an oversteering vehicle [m/s]; +inf when K_us >= 0.
  double criticalSpeed() const;

  const VehicleParams& params() const { return params_; }
  const BicycleOptions& options() const { return options_; }

 private:
  VehicleParams params_;
  BicycleOptions options_;
};

}  // namespace truckmpc::vehicle
