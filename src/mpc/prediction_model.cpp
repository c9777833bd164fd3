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
  const double v = std::abs(vx_mps);
  const double ta = steering_lag_s_;
  // tau_r = sigma / v; at standstill the relaxation never completes (share 0 if sigma > 0).
  if (relaxation_m_ > 0.0 && !(v > 0.0)) return 0.0;
  const double tr = relaxation_m_ > 0.0 ? relaxation_m_ / v : 0.0;
  if (!(dt_s > 0.0)) return 0.0;
  if (ta <= 0.0 && tr <= 0.0) return 1.0;
  if (ta <= 0.0 || tr <= 0.0) return 1.0 - std::exp(-dt_s / std::max(ta, tr));
  if (std::abs(ta - tr) < 1e-9 * std::max(ta, tr)) {
    return 1.0 - (1.0 + dt_s / ta) * std::exp(-dt_s / ta);
  }
  return 1.0 - (ta * std::exp(-dt_s / ta) - tr * std::exp(-dt_s / tr)) / (ta - tr);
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
