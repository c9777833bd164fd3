// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#pragma once
// Dynamically consistent references for controller tests: the bicycle model itself, driven by a
// smooth input sequence, so that z_ref,i+1 = f_d(z_ref,i, u_ref,i) exactly.

#include <cmath>
#include <vector>

#include "truckmpc/vehicle/bicycle_model.hpp"

namespace truckmpc::mpc::testing {

struct ConsistentReference {
  std::vector<State> z;
  std::vector<Input> u;
};

inline ConsistentReference makeConsistentReference(const vehicle::BicycleModel& model, int steps,
                                                   double dt, double v0, double accel_amp,
                                                   double steer_amp) {
  ConsistentReference ref;
  State z = State::Zero();
  z[kVx] = v0;
  for (int i = 0; i < steps; ++i) {
    const double t = i * dt;
    const Input u(accel_amp * std::sin(0.3 * t), steer_amp * std::sin(0.5 * t));
    ref.z.push_back(z);
    ref.u.push_back(u);
    z = model.step(z, u, dt);
  }
  return ref;
}

}  // namespace truckmpc::mpc::testing
