// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#include "truckmpc/mpc/prediction_model.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace truckmpc::mpc {

BicyclePrediction::BicyclePrediction(const vehicle::VehicleParams& params,
                                     const vehicle::BicycleOptions& options, int substeps)
    : model_(params, options),
      substeps_(substeps),
      relaxation_m_(params.tyre.relaxation_length_m),
      steering_lag_s_(params.steering.time_constant_s) {
  if (substeps < 1 || substeps > 64 || (substeps & (substeps - 1)) != 0) {
    throw std::invalid_argument("prediction substeps " + std::to_string(substeps) +
                                " is not allowed; allowed: a power of two in [1, 64]");
  }
}

double BicyclePrediction::steeringStepShare(double vx_mps, double dt_s) const noexcept {
  if (!(dt_s > 0.0)) return 0.0;
  // In rates (1/tau), so that a tyre lag that never completes (v -> 0) gives 0, not inf / inf:
  // a = 1 / tau_a, b = v / sigma; a lag that is absent has no rate.
  const bool actuator = steering_lag_s_ > 0.0, tyre = relaxation_m_ > 0.0;
  const double a = actuator ? 1.0 / steering_lag_s_ : 0.0;
  const double b = tyre ? std::abs(vx_mps) / relaxation_m_ : 0.0;
  if (tyre && !(b >= 0.0)) return 0.0;  // NaN speed
  if (!actuator && !tyre) return 1.0;
  if (!actuator || !tyre) return 1.0 - std::exp(-(actuator ? a : b) * dt_s);
  if (std::abs(a - b) <= 1e-6 * std::max(a, b)) {  // equal lags: 1 - (1 + r t) e^(-r t)
    const double r = 0.5 * (a + b);
    return 1.0 - (1.0 + r * dt_s) * std::exp(-r * dt_s);
  }
  // 1 - (tau_a e^(-t/tau_a) - tau_r e^(-t/tau_r)) / (tau_a - tau_r), in rates.
  return 1.0 - (a * std::exp(-b * dt_s) - b * std::exp(-a * dt_s)) / (a - b);
}

void BicyclePrediction::continuous(const State& z, const Input& u, StateMatrix& A, InputMatrix& B,
                                   State& f) const noexcept {
  model_.jacobians(z, u, A, B);
  f = model_.derivative(z, u);
}

void BicyclePrediction::linearise(const State& z, const Input& u, double dt,
                                  Linearisation& out) const noexcept {
  model_.jacobians(z, u, out.A_c, out.B_c);
  out.f_c = model_.derivative(z, u);
  if (model_.options().integrator == vehicle::Integrator::kEuler && substeps_ == 1) {
    out.A_d = StateMatrix::Identity() + dt * out.A_c;
    out.B_d = dt * out.B_c;
    out.z_next = z + dt * out.f_c;
  } else if (model_.options().integrator == vehicle::Integrator::kEuler) {
    // N Euler sub-steps of the linearisation, by repeated doubling: (P, Q) -> (P^2, Q + P Q).
    // It is the Jacobian of N Euler steps of the model linearised at (z, u), not of N Euler steps
    // of the nonlinear model (which would need the Jacobians at every sub-step).
    const double h = dt / substeps_;
    StateMatrix P = StateMatrix::Identity() + h * out.A_c;
    InputMatrix Q = h * out.B_c;
    for (int n = 1; n < substeps_; n *= 2) {
      Q += P * Q;
      P = (P * P).eval();
    }
    out.A_d = P;
    out.B_d = Q;
    out.z_next = z;
    for (int n = 0; n < substeps_; ++n) out.z_next += h * model_.derivative(out.z_next, u);
  } else {
    out.z_next = model_.stepWithJacobians(z, u, dt, out.A_d, out.B_d);
  }
}

State BicyclePrediction::step(const State& z, const Input& u, double dt) const noexcept {
  if (model_.options().integrator != vehicle::Integrator::kEuler) return model_.step(z, u, dt);
  if (substeps_ == 1) return z + dt * model_.derivative(z, u);
  const double h = dt / substeps_;
  State zn = z;
  for (int n = 0; n < substeps_; ++n) zn += h * model_.derivative(zn, u);
  return zn;
}

}  // namespace truckmpc::mpc
