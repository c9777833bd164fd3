// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// The Riccati terminal cost (MpcSettings::riccati_terminal_cost): the doubling solver against the
// scalar closed form and against the plain Riccati recursion on the truck model, the cache's
// heading rotation against a DARE solved at that heading, and the closed-loop sweep over speed x
// initial offset on the bicycle plant above the model's critical speed.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include <cmath>
#include <vector>

#include "mpc/detail/terminal_cost.hpp"
#include "truckmpc/mpc/mpc_controller.hpp"
#include "truckmpc/mpc/prediction_model.hpp"
#include "truckmpc/vehicle/bicycle_model.hpp"
#include "truckmpc/vehicle/vehicle_file.hpp"

namespace truckmpc::mpc {
namespace {

// Scalar DARE p = q + a^2 p - a^2 b^2 p^2 / (r + b^2 p): b^2 p^2 + (r (1 - a^2) - q b^2) p - q r
// = 0, the positive root.
double scalarDare(double a, double b, double q, double r) {
  const double c1 = r * (1 - a * a) - q * b * b;
  return (-c1 + std::sqrt(c1 * c1 + 4 * b * b * q * r)) / (2 * b * b);
}

TEST(TerminalCost, DoublingMatchesTheScalarClosedForm) {
  // Six decoupled modes: two driven (one unstable), four undriven and stable (p = q / (1 - a^2)).
  StateMatrix A = StateMatrix::Zero();
  const double a[6] = {1.05, 0.9, 0.5, -0.3, 0.8, 0.1};
  for (int i = 0; i < 6; ++i) A(i, i) = a[i];
  InputMatrix B = InputMatrix::Zero();
  B(0, 0) = 0.2;
  B(1, 1) = 0.5;
  const State q = (State() << 3, 2, 1, 4, 0.5, 2).finished();
  const Input r(0.7, 1.5);
  StateMatrix P;
  ASSERT_TRUE(detail::solveDare(A, B, q, r, P));
  EXPECT_NEAR(P(0, 0), scalarDare(a[0], 0.2, q[0], r[0]), 1e-9 * P(0, 0));
  EXPECT_NEAR(P(1, 1), scalarDare(a[1], 0.5, q[1], r[1]), 1e-9 * P(1, 1));
  for (int i = 2; i < 6; ++i) EXPECT_NEAR(P(i, i), q[i] / (1 - a[i] * a[i]), 1e-9) << i;
  EXPECT_NEAR((P - StateMatrix(P.diagonal().asDiagonal())).norm(), 0.0, 1e-9);
}

TEST(TerminalCost, UncontrollableUnstableModeHasNoSolution) {
  StateMatrix A = StateMatrix::Identity() * 0.5;
  A(2, 2) = 1.2;  // unstable and not driven: no stabilising solution
  InputMatrix B = InputMatrix::Zero();
  B(0, 0) = 1.0;
  B(1, 1) = 1.0;
  StateMatrix P = StateMatrix::Constant(7.0);
  EXPECT_FALSE(detail::solveDare(A, B, State::Ones(), Input::Ones(), P));
  EXPECT_EQ(P(0, 0), 7.0);  // untouched
}

// The truck's prediction model at 20 m/s (above its critical speed): the doubling's P equals the
// limit of the plain recursion P <- Q + A'PA - A'PB (R + B'PB)^-1 B'PA from P = Q.
TEST(TerminalCost, DoublingMatchesTheRiccatiRecursionOnTheTruck) {
  const auto params = vehicle::loadDefaultTruck();
  const MpcSettings s;
  const BicyclePrediction model(params, s.model, s.prediction_substeps);
  State z = State::Zero();
  z[kVx] = 20.0;
  Linearisation lin;
  model.linearise(z, Input::Zero(), s.dt_s, lin);
  StateMatrix P;
  ASSERT_TRUE(detail::solveDare(lin.A_d, lin.B_d, s.q_diag, s.r_diag, P));
  const StateMatrix Q = s.q_diag.asDiagonal();
  const Eigen::Matrix2d R = s.r_diag.asDiagonal();
  StateMatrix Pr = Q;
  for (int it = 0; it < 200000; ++it) {
    const Eigen::Matrix2d S = R + lin.B_d.transpose() * Pr * lin.B_d;
    const Eigen::Matrix<double, 2, 6> K = S.inverse() * lin.B_d.transpose() * Pr * lin.A_d;
    const StateMatrix next = Q + lin.A_d.transpose() * Pr * lin.A_d -
                             (lin.B_d.transpose() * Pr * lin.A_d).transpose() * K;
    const double change = (next - Pr).norm();
    Pr = next;
    if (change < 1e-12 * Pr.norm()) break;
  }
  EXPECT_LT((P - Pr).norm(), 1e-7 * Pr.norm());
  // And the closed loop A - B K is stable (spectral radius < 1).
  const Eigen::Matrix2d S = R + lin.B_d.transpose() * P * lin.B_d;
  const StateMatrix Acl = lin.A_d - lin.B_d * (S.inverse() * lin.B_d.transpose() * P * lin.A_d);
  EXPECT_LT(Acl.eigenvalues().cwiseAbs().maxCoeff(), 1.0);
}

// The cached weight at heading psi equals the DARE solved directly on the model linearised at
// that heading (the rotation is exact for a position weight q_X = q_Y).
TEST(TerminalCost, HeadingRotationEqualsTheDareAtThatHeading) {
  const auto params = vehicle::loadDefaultTruck();
  const MpcSettings s;
  const BicyclePrediction model(params, s.model, s.prediction_substeps);
  detail::TerminalCost cache;
  cache.init();
  for (const double psi : {0.0, 0.7, -2.2, 3.1}) {
    State z = State::Zero();
    z[kPsi] = psi;
    z[kVx] = 17.3;  // on a bin: 173 x 0.1 m/s
    StateMatrix P;
    ASSERT_TRUE(cache.weight(model, s, z, P));
    Linearisation lin;
    model.linearise(z, Input::Zero(), s.dt_s, lin);
    StateMatrix Pd;
    ASSERT_TRUE(detail::solveDare(lin.A_d, lin.B_d, s.q_diag, s.r_diag, Pd));
    EXPECT_LT((P - Pd).norm(), 1e-6 * Pd.norm()) << psi;
  }
}

TEST(TerminalCost, DirectionDependentPositionWeightIsRejected) {
  MpcSettings s;
  s.riccati_terminal_cost = true;
  s.q_diag[kY] = 2.0 * s.q_diag[kX];
  EXPECT_THROW(s.validate(), std::invalid_argument);
  s.riccati_terminal_cost = false;
  EXPECT_NO_THROW(s.validate());
}

// Straight road at speed v, started `offset` to the left, on the bicycle plant (the prediction
// model itself, open-loop unstable above its critical speed of about 14 m/s): with the Riccati
// terminal cost and the complete-a_y limit the truck converges, |lateral error| < 0.1 m for the
// last 5 s of 20 s, at every speed and offset of the sweep.
TEST(TerminalCost, ClosedLoopConvergesOverSpeedAndOffset) {
  const auto params = vehicle::loadDefaultTruck();
  MpcSettings s;
  s.riccati_terminal_cost = true;
  s.lateral_accel_transient = true;
  const vehicle::BicycleModel plant(params);
  const double dt = s.dt_s;
  for (const double v : {5.0, 10.0, 15.0, 20.0, 25.0}) {
    for (const double offset : {0.5, 1.0}) {
      MpcController ctrl(params, s);
      const int steps = 400;
      std::vector<State> zr(steps + s.horizon + 1);
      std::vector<Input> ur(zr.size(), Input::Zero());
      for (std::size_t i = 0; i < zr.size(); ++i) zr[i] << v * dt * i, 0, 0, v, 0, 0;
      State z = zr[0];
      z[kY] = offset;
      Input u_prev = Input::Zero();
      double late_max = 0.0;
      for (int k = 0; k < steps; ++k) {
        MpcInput in;
        in.z0 = z;
        in.z_ref = std::span<const State>(zr).subspan(k, s.horizon + 1);
        in.u_ref = std::span<const Input>(ur).subspan(k, s.horizon + 1);
        in.u_prev = u_prev;
        const auto& r = ctrl.step(in);
        ASSERT_EQ(r.status, MpcStatus::kOptimal) << v << " " << offset << " " << k;
        z = plant.step(z, r.u, dt);
        u_prev = r.u;
        if (k >= steps - 100) late_max = std::max(late_max, std::abs(z[kY]));
      }
      EXPECT_LT(late_max, 0.1) << "v " << v << " offset " << offset;
    }
  }
}

}  // namespace
}  // namespace truckmpc::mpc
