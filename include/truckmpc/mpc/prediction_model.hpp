// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#pragma once

/// @file
/// The prediction model of the MPC behind a small interface: what the controller asks of a model
/// is its continuous dynamics with their Jacobians (for the lateral-acceleration rows), its
/// discrete prediction step over T_s with that step's Jacobians (eq. 3.3, for the condensed
/// prediction) and the discrete step alone (for the fallback's prediction). The dynamic bicycle
/// model (thesis eq. 2.13 / 5.2) is the first implementation; a model with more states (actuator
/// lags, a trailer) implements the same functions. Every implementation is run through the
/// shared tests of tests/mpc/test_prediction_models.cpp (finite-difference Jacobians and the
/// closed-form controller checks) by one entry in tests/mpc/prediction_model_registry.hpp.

#include "truckmpc/common/types.hpp"
#include "truckmpc/vehicle/bicycle_model.hpp"
#include "truckmpc/vehicle/vehicle_params.hpp"

namespace truckmpc::mpc {

/// The model linearised at one point (z, u) over one sample time T_s.
struct Linearisation {
  StateMatrix A_c = StateMatrix::Zero();  ///< df/dz of the continuous dynamics [1/s]
  InputMatrix B_c = InputMatrix::Zero();  ///< df/du
  State f_c = State::Zero();              ///< f(z, u) [state units / s]
  StateMatrix A_d = StateMatrix::Zero();  ///< dF/dz of the discrete prediction step F [-]
  InputMatrix B_d = InputMatrix::Zero();  ///< dF/du
  State z_next = State::Zero();           ///< F(z, u), the predicted state after T_s
};

/// A prediction model: immutable parameters and pure, noexcept functions (no scratch state).
class PredictionModel {
 public:
  virtual ~PredictionModel() = default;
  /// Number of states. The controller is built for kNumStates (it throws std::invalid_argument
  /// for another value); the number is part of the interface so that a model with extra states
  /// is recognised rather than silently truncated.
  virtual int numStates() const noexcept = 0;
  /// Continuous dynamics f(z, u) and its Jacobians A = df/dz, B = df/du at (z, u).
  virtual void continuous(const State& z, const Input& u, StateMatrix& A, InputMatrix& B,
                          State& f) const noexcept = 0;
  /// Continuous and discrete linearisation at (z, u) over dt_s [s]: out.z_next = F(z, u) equals
  /// step(z, u, dt_s); out.A_d, out.B_d are the Jacobians of the discrete step as the model
  /// defines them (BicyclePrediction: exact for one Euler or RK4 step; with N Euler sub-steps the
  /// N-step map of the dynamics linearised at (z, u), which the FD test checks as such).
  virtual void linearise(const State& z, const Input& u, double dt_s,
                         Linearisation& out) const noexcept = 0;
  /// The discrete prediction step F(z, u) over dt_s [s].
  virtual State step(const State& z, const Input& u, double dt_s) const noexcept = 0;

  /// The share of a steering step's immediate effect on the front tyre force that the vehicle
  /// the model stands for has reached dt_s [s] after the step, at speed vx_mps [m/s]: 1 where
  /// the model's own response is the vehicle's; below 1 where the vehicle has lags the model does
  /// not (a steering actuator, tyre relaxation). The a_y rows size the jump of v_y_dot after a
  /// steering step with it (MpcSettings::lateral_accel_steering_step).
  virtual double steeringStepShare(double vx_mps, double dt_s) const noexcept {
    (void)vx_mps;
    (void)dt_s;
    return 1.0;
  }
};

/// The dynamic bicycle model of vehicle::BicycleModel as the prediction: `substeps` forward
/// Euler steps of dt / substeps per sample time (substeps a power of two; 1 = thesis eq. 5.2),
/// or one RK4 step when the options choose Integrator::kRk4 (substeps then unused).
class BicyclePrediction final : public PredictionModel {
 public:
  BicyclePrediction(const vehicle::VehicleParams& params, const vehicle::BicycleOptions& options,
                    int substeps);

  int numStates() const noexcept override { return kNumStates; }
  void continuous(const State& z, const Input& u, StateMatrix& A, InputMatrix& B,
                  State& f) const noexcept override;
  void linearise(const State& z, const Input& u, double dt_s,
                 Linearisation& out) const noexcept override;
  State step(const State& z, const Input& u, double dt_s) const noexcept override;
  /// The bicycle model's tyres and steering respond at once; the vehicle's steering actuator
  /// (first-order lag tau_a, VehicleParams::steering) and tyre relaxation (tau_r = sigma / v_x,
  /// BurckhardtParams::relaxation_length_m) are two first-order lags in series: the step
  /// response 1 - (tau_a e^(-t/tau_a) - tau_r e^(-t/tau_r)) / (tau_a - tau_r) at t = dt_s.
  double steeringStepShare(double vx_mps, double dt_s) const noexcept override;

  const vehicle::BicycleModel& model() const { return model_; }
  int substeps() const { return substeps_; }

 private:
  vehicle::BicycleModel model_;
  int substeps_;
  double relaxation_m_;
  double steering_lag_s_;
};

}  // namespace truckmpc::mpc
