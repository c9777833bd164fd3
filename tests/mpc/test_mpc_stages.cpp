// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// Each stage of the MPC step (src/mpc/detail/mpc_stages.hpp) on its own, against a closed form
// or a brute-force computation: linearise, condensePrediction, condenseCost, the constraint
// families, solve (with the shifted warm start) and unpack.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "mpc/detail/mpc_stages.hpp"
#include "mpc/mpc_test_util.hpp"
#include "truckmpc/vehicle/vehicle_file.hpp"

namespace truckmpc::mpc::detail {
namespace {

constexpr double kDt = 0.05;
constexpr double kInf = std::numeric_limits<double>::infinity();

// Stage data for one step at horizon H on a reference of the bicycle model.
struct Fixture {
  vehicle::VehicleParams params = vehicle::loadDefaultTruck();
  MpcSettings s;
  std::shared_ptr<BicyclePrediction> model;
  vehicle::BicycleModel bicycle{params};
  testing::ConsistentReference ref;
  QpLayout l;
  std::vector<Linearisation> lin;
  std::vector<State> c;
  Condensed cd;
  qp::QpProblem q;
  Plan plan;
  MpcInput in;
  explicit Fixture(int H, int substeps = 1) {
    s.horizon = H;
    s.prediction_substeps = substeps;
    model = std::make_shared<BicyclePrediction>(params, s.model, substeps);
    ref = testing::makeConsistentReference(bicycle, 60, kDt, 10.0, 0.2, 0.03);
    l = QpLayout::make(H, s.max_vehicles);
    lin.assign(H, Linearisation{});
    c.assign(H, State::Zero());
    cd.resize(l, s);
    q.H.setZero(l.n, l.n);
    q.f.setZero(l.n);
    q.A_eq.setZero(0, l.n);
    q.b_eq.setZero(0);
    q.C.setZero(l.m, l.n);
    q.l_c.setConstant(l.m, -kInf);
    q.u_c.setConstant(l.m, kInf);
    q.l.setConstant(l.n, -kInf);
    q.u.setConstant(l.n, kInf);
    plan.z.assign(H + 1, State::Zero());
    plan.u.assign(H, Input::Zero());
    in.z0 = ref.z[0];
    in.z0[kY] += 0.05;
    in.z_ref = std::span<const State>(ref.z).first(H + 1);
    in.u_ref = std::span<const Input>(ref.u).first(H + 1);
    in.u_prev = ref.u[0];
  }
  void condense() {
    linearise(*model, s, in, lin, c);
    condensePrediction(lin, c, in, cd);
  }
};

// A consistent reference of one Euler step is a trajectory of the prediction: c = 0; A_d = I +
// T_s A_c; a heading that jumps by 2 pi between samples leaves c_psi near zero (wrapped).
TEST(MpcStages, LineariseGivesZeroResidualOnAConsistentReference) {
  Fixture f(8);
  std::vector<State> zr(f.ref.z.begin(), f.ref.z.begin() + 9);
  for (int i = 4; i <= 8; ++i) zr[i][kPsi] += 2.0 * M_PI;
  f.in.z_ref = zr;
  linearise(*f.model, f.s, f.in, f.lin, f.c);
  for (int i = 0; i < 8; ++i) {
    EXPECT_LT(f.c[i].cwiseAbs().maxCoeff(), 1e-9) << i;
    EXPECT_LT((f.lin[i].A_d - (StateMatrix::Identity() + kDt * f.lin[i].A_c)).cwiseAbs().maxCoeff(),
              1e-15);
  }
  f.s.affine_residual = false;
  f.in.z_ref = std::span<const State>(f.ref.z).first(9);
  std::vector<Input> ur(f.ref.u.begin(), f.ref.u.begin() + 9);
  for (auto& u : ur) u[kSteer] += 0.05;  // inconsistent: the residual would not be zero
  f.in.u_ref = ur;
  linearise(*f.model, f.s, f.in, f.lin, f.c);
  for (const auto& ci : f.c) EXPECT_EQ(ci, State::Zero());
}

// Gamma and e from planted random A_d, B_d, c: against a column-by-column simulation.
TEST(MpcStages, CondensePredictionEqualsForwardSimulation) {
  Fixture f(7);
  std::mt19937 rng(3);
  std::normal_distribution<double> g(0.0, 0.3);
  for (int i = 0; i < 7; ++i) {
    f.lin[i].A_d = StateMatrix::Identity() + StateMatrix::NullaryExpr([&] { return g(rng); });
    f.lin[i].B_d = InputMatrix::NullaryExpr([&] { return g(rng); });
    f.c[i] = State::NullaryExpr([&] { return g(rng); });
  }
  condensePrediction(f.lin, f.c, f.in, f.cd);
  auto simulate = [&](const Eigen::VectorXd& ut, bool free) {
    Eigen::VectorXd out(42);
    State zt = free ? State(f.in.z0 - f.in.z_ref[0]) : State::Zero();
    for (int i = 0; i < 7; ++i) {
      zt =
          f.lin[i].A_d * zt + f.lin[i].B_d * ut.segment<2>(2 * i) + (free ? f.c[i] : State::Zero());
      out.segment<6>(6 * i) = zt;
    }
    return out;
  };
  for (int j = 0; j < 14; ++j) {
    EXPECT_LT(
        (f.cd.Gamma.col(j) - simulate(Eigen::VectorXd::Unit(14, j), false)).cwiseAbs().maxCoeff(),
        1e-12);
  }
  EXPECT_LT((f.cd.e - simulate(Eigen::VectorXd::Zero(14), true)).cwiseAbs().maxCoeff(), 1e-12);
}

// H and f of the recursions against the dense products 2 (G' Q G + R + D' Rd D), 2 (G' Q e + D'
// Rd d).
TEST(MpcStages, CondenseCostEqualsDenseProducts) {
  Fixture f(9, 8);
  f.in.u_prev = Input(0.1, -0.02);
  f.condense();
  condenseCost(f.s, f.in, f.lin, f.cd, f.q);
  const int H = 9, nu = 18;
  Eigen::VectorXd rbar(nu), rdbar(nu), dvec(nu);
  Eigen::MatrixXd D = Eigen::MatrixXd::Zero(nu, nu);
  for (int i = 0; i < H; ++i) {
    rbar.segment<2>(2 * i) = f.s.r_diag;
    rdbar.segment<2>(2 * i) = f.s.rate_weight_diag;
    D.block<2, 2>(2 * i, 2 * i).setIdentity();
    if (i > 0) D.block<2, 2>(2 * i, 2 * (i - 1)) = -Eigen::Matrix2d::Identity();
    dvec.segment<2>(2 * i) =
        i == 0 ? Input(f.ref.u[0] - f.in.u_prev) : Input(f.ref.u[i] - f.ref.u[i - 1]);
  }
  const Eigen::MatrixXd& G = f.cd.Gamma;
  const Eigen::MatrixXd Hd =
      2.0 * (G.transpose() * f.cd.qbar.asDiagonal() * G + Eigen::MatrixXd(rbar.asDiagonal()) +
             D.transpose() * rdbar.asDiagonal() * D);
  const Eigen::VectorXd fd = 2.0 * (G.transpose() * f.cd.qbar.asDiagonal() * f.cd.e +
                                    D.transpose() * rdbar.asDiagonal() * dvec);
  EXPECT_LT((Hd - f.q.H.topLeftCorner(nu, nu)).cwiseAbs().maxCoeff(),
            1e-9 * Hd.cwiseAbs().maxCoeff());
  EXPECT_LT((fd - f.q.f.head(nu)).cwiseAbs().maxCoeff(),
            1e-9 * std::max(1.0, fd.cwiseAbs().maxCoeff()));
}

// Bounds on u~ are the input limits minus the reference: with the safety layer the braking
// limit is the emergency deceleration (the comfort one is a soft row), without it a_min.
TEST(MpcStages, InputBoundsAreLimitsMinusReference) {
  Fixture f(6);
  inputBounds(f.s, f.in, f.l, f.q);
  for (int i = 0; i < 6; ++i) {
    EXPECT_DOUBLE_EQ(f.q.l(2 * i) + f.ref.u[i][kAccel], -f.s.emergency_decel_mps2);
  }
  f.s.emergency_braking = false;
  inputBounds(f.s, f.in, f.l, f.q);
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(f.q.l(2 * i) + f.ref.u[i][kAccel], f.s.accel_min_mps2);
    EXPECT_EQ(f.q.u(2 * i) + f.ref.u[i][kAccel], f.s.accel_max_mps2);
    EXPECT_DOUBLE_EQ(f.q.u(2 * i + 1) + f.ref.u[i][kSteer], f.s.steer_max_rad);
    EXPECT_DOUBLE_EQ(f.q.l(2 * i + 1) + f.ref.u[i][kSteer], -f.s.steer_max_rad);
  }
  EXPECT_EQ(f.q.l(f.l.nu), -kInf);  // the slacks are not touched
}

// A planted input sequence: row i of the rate rows holds u_i - u_{i-1} (u_{-1} = u_prev) within
// rate * T_s exactly when the sequence does.
TEST(MpcStages, InputRateRowsBoundTheChanges) {
  Fixture f(5);
  f.in.u_prev = Input(0.3, 0.01);
  // The constant structure as the controller sets it.
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 2; ++j) {
      f.q.C(2 * i + j, 2 * i + j) = 1.0;
      if (i > 0) f.q.C(2 * i + j, 2 * (i - 1) + j) = -1.0;
    }
  inputRateRows(f.s, f.in, f.l, f.q);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(f.l.n);
  std::vector<Input> u(5);
  for (int i = 0; i < 5; ++i) {
    u[i] = Input(0.3 + 0.9 * (i + 1), 0.01 + 0.1 * (i + 1));  // jerk 18 < 20, 2 rad/s < 3
    x.segment<2>(2 * i) = u[i] - f.ref.u[i];
  }
  const Eigen::VectorXd v = f.q.C * x;
  for (int r = 0; r < 10; ++r) {
    EXPECT_GE(v(r), f.q.l_c(r) - 1e-12) << r;
    EXPECT_LE(v(r), f.q.u_c(r) + 1e-12) << r;
  }
  x(2 * 3 + 1) += 0.06;  // delta_3 - delta_2 = 0.16 > 0.15: row 7 violated, no other
  const Eigen::VectorXd w = f.q.C * x;
  for (int r = 0; r < 10; ++r) {
    const bool inside = w(r) >= f.q.l_c(r) - 1e-12 && w(r) <= f.q.u_c(r) + 1e-12;
    EXPECT_EQ(inside, r != 7) << r;
  }
}

// Row value minus bound = predicted error minus Delta (upper), -Delta minus error (lower).
TEST(MpcStages, StateErrorRowsBoundThePredictedErrors) {
  Fixture f(6, 8);
  f.s.soft_bound_course = false;  // the thesis' heading bound: every row is one state error
  f.condense();
  stateErrorRows(f.s, f.in, f.l, f.cd, f.q);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(f.l.n);
  x.head(f.l.nu) = 0.01 * Eigen::VectorXd::LinSpaced(f.l.nu, -1.0, 1.0);
  const Eigen::VectorXd zt = f.cd.Gamma * x.head(f.l.nu) + f.cd.e;
  const Eigen::VectorXd v = f.q.C * x;
  for (int k = 1; k <= 6; ++k)
    for (int c = 0; c < 6; ++c) {
      const int r = f.l.row_state + 2 * (6 * (k - 1) + c);
      EXPECT_NEAR(v(r) - f.q.u_c(r), zt(6 * (k - 1) + c) - f.s.state_error_max[c], 1e-9);
      EXPECT_NEAR(v(r + 1) - f.q.l_c(r + 1), zt(6 * (k - 1) + c) + f.s.state_error_max[c], 1e-9);
    }
  Fixture g(6, 8);
  g.s.soft_state_bounds = false;
  g.condense();
  stateErrorRows(g.s, g.in, g.l, g.cd, g.q);
  EXPECT_EQ(g.q.C.cwiseAbs().maxCoeff(), 0.0);  // no rows without the bounds
}

// The default angle row bounds the course error chi~ = psi~ + atan(v_y / v_x) - atan(v_y,ref /
// v_x,ref): against the exact course of the predicted states, to second order in the deviation.
TEST(MpcStages, CourseErrorRowIsHeadingPlusSideSlip) {
  Fixture f(6, 8);
  ASSERT_TRUE(f.s.soft_bound_course);
  f.condense();
  stateErrorRows(f.s, f.in, f.l, f.cd, f.q);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(f.l.n);
  x.head(f.l.nu) = 0.01 * Eigen::VectorXd::LinSpaced(f.l.nu, -1.0, 1.0);
  const Eigen::VectorXd zt = f.cd.Gamma * x.head(f.l.nu) + f.cd.e;
  const Eigen::VectorXd v = f.q.C * x;
  double slip_part = 0.0;
  for (int k = 1; k <= 6; ++k) {
    const State& zr = f.in.z_ref[k];
    const State z = zr + zt.segment<6>(6 * (k - 1));
    const double slip = std::atan2(z[kVy], z[kVx]) - std::atan2(zr[kVy], zr[kVx]);
    const double course = zt(6 * (k - 1) + kPsi) + slip;
    slip_part = std::max(slip_part, std::abs(slip));
    const int r = f.l.row_state + 2 * (6 * (k - 1) + kPsi);
    EXPECT_NEAR(v(r) - f.q.u_c(r), course - f.s.state_error_max[kPsi], 1e-6) << k;
    EXPECT_NEAR(v(r + 1) - f.q.l_c(r + 1), course + f.s.state_error_max[kPsi], 1e-6) << k;
  }
  EXPECT_GT(slip_part, 1e-4);  // the side slip's share is far above the tolerance
}

// The a_y row on a cold start (transient model): its value for a small planted u~ is the a_y of
// the nonlinear model along the linear prediction, minus v_y_dot at the reference (the value
// there is taken as the steady v_x psi_dot), to second order in u~.
// The a_y rows against the bicycle model's a_y, perturbed by small input deviations: the complete
// a_y = v_y_dot + v_x psi_dot (lateral_accel_transient) and the steady v_x psi_dot alone, each
// plus the steering step's jump (p - w) g (delta_i - delta_{i-1}) with g = d v_y_dot / d delta
// at the reference, w the row's weight on v_y_dot (1 and 0) and p = 1 - exp(-v_x T_s / sigma) the
// share of the jump the thesis truck's tyre relaxation (sigma = 0.6 m) lets through in one hold.
void expectLateralAccelRows(bool transient) {
  Fixture f(6, 8);
  f.s.lateral_accel_transient = transient;
  f.s.lateral_accel_transient_from_mps = 30.0;  // steady part alone where not transient
  f.s.lateral_accel_transient_full_mps = 40.0;
  f.condense();
  lateralAccelRows(*f.model, f.s, f.in, f.l, f.lin, f.cd, f.plan, f.q);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(f.l.n);
  x.head(f.l.nu) = 1e-3 * Eigen::VectorXd::LinSpaced(f.l.nu, -1.0, 1.0);
  const Eigen::VectorXd zt = f.cd.Gamma * x.head(f.l.nu) + f.cd.e;
  const Eigen::VectorXd v = f.q.C * x;
  const double sigma = f.params.tyre.relaxation_length_m;
  ASSERT_GT(sigma, 0.0);
  ASSERT_EQ(f.params.steering.time_constant_s, 0.0);
  const double w = transient ? 1.0 : 0.0;
  for (int i = 0; i < 6; ++i) {
    const State z = f.ref.z[i] + (i == 0 ? f.cd.zt0 : State(zt.segment<6>(6 * (i - 1))));
    const Input u = f.ref.u[i] + x.segment<2>(2 * i);
    const Input u_before = i == 0 ? f.in.u_prev : Input(f.ref.u[i - 1] + x.segment<2>(2 * i - 2));
    const State fz = f.bicycle.derivative(z, u);
    const State f0 = f.bicycle.derivative(f.ref.z[i], f.ref.u[i]);
    StateMatrix A;
    InputMatrix B;
    f.bicycle.jacobians(f.ref.z[i], f.ref.u[i], A, B);
    const double p = 1.0 - std::exp(-f.ref.z[i][kVx] * kDt / sigma);
    const double jump = (p - w) * B(kVy, kSteer) * (u[kSteer] - u_before[kSteer]);
    const double ay = w * (fz[kVy] - f0[kVy]) + z[kVx] * fz[kPsi] + jump;
    const int r = f.l.row_ay + 2 * i;
    EXPECT_NEAR(v(r) - f.q.u_c(r), ay - f.s.lateral_accel_max_mps2, 1e-4) << i;
    EXPECT_NEAR(v(r + 1) - f.q.l_c(r + 1), ay + f.s.lateral_accel_max_mps2, 1e-4) << i;
  }
}

TEST(MpcStages, LateralAccelRowsAreTheLinearisedAccel) {
  expectLateralAccelRows(true);
}

TEST(MpcStages, SteadyLateralAccelRowsAddTheSteeringStepsJump) {
  expectLateralAccelRows(false);
}

// Without an estimate of v_y (MpcInput::lateral_velocity_estimated = false, the kinematic EKF's
// l_r r) the complete a_y row of the first step does not move with z0's v_y, and with z0's yaw
// rate only through the steady part v_x r; with it the row moves by the model's d a_y / d(v_y, r)
// = A_{v_y,.} + v_x d(psi_dot)/d(.) times the change.
TEST(MpcStages, FirstAccelRowIgnoresAGuessedLateralVelocity) {
  auto bound = [](bool estimated, double dvy, double dr) {
    Fixture f(6, 8);
    f.s.lateral_accel_transient = true;
    f.in.lateral_velocity_estimated = estimated;
    f.in.z0[kVy] += dvy;
    f.in.z0[kYawRate] += dr;
    f.condense();
    lateralAccelRows(*f.model, f.s, f.in, f.l, f.lin, f.cd, f.plan, f.q);
    return f.q.u_c(f.l.row_ay);
  };
  Fixture f(6, 8);
  StateMatrix A;
  InputMatrix B;
  f.bicycle.jacobians(f.ref.z[0], f.ref.u[0], A, B);
  const double vx = f.ref.z[0][kVx];
  EXPECT_NEAR(bound(false, 0.1, 0.0), bound(false, 0.0, 0.0), 1e-12);
  EXPECT_NEAR(bound(false, 0.0, 0.01) - bound(false, 0.0, 0.0), -vx * 0.01, 1e-9);
  EXPECT_NEAR(bound(true, 0.1, 0.0) - bound(true, 0.0, 0.0), -A(kVy, kVy) * 0.1, 1e-9);
  EXPECT_NEAR(bound(true, 0.0, 0.01) - bound(true, 0.0, 0.0), -(A(kVy, kYawRate) + vx) * 0.01,
              1e-9);
}

// The gap rows against the gap of the linear prediction to a constant-velocity vehicle in the
// frame of the reference heading; the first step's rows and the rows of a vehicle behind are
// free and zero, and they are zeroed when the vehicle leaves.
TEST(MpcStages, DistanceRowsAreTheLinearisedGap) {
  Fixture f(10, 8);
  f.condense();
  OtherVehicle lead;
  lead.x_m = 30.0;
  lead.speed_mps = 8.0;
  f.in.vehicles = std::span<const OtherVehicle>(&lead, 1);
  std::vector<std::uint8_t> written(f.l.m - f.l.row_dist, 0);
  const Footprint half{0.5 * f.params.chassis.width_m, 0.0, 0.0};
  EXPECT_EQ(distanceRows(f.s, f.in, f.l, f.cd, f.plan, half, written, f.q), 1);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(f.l.n);
  x.head(f.l.nu) = 0.05 * Eigen::VectorXd::LinSpaced(f.l.nu, -1.0, 1.0);
  const Eigen::VectorXd zt = f.cd.Gamma * x.head(f.l.nu) + f.cd.e;
  const Eigen::VectorXd v = f.q.C * x;
  for (int k = 1; k <= 10; ++k) {
    const int r = f.l.distanceRow(0, k);
    if (k == 1) {
      EXPECT_EQ(f.q.l_c(r), -kInf);
      EXPECT_EQ(f.q.C.row(r).cwiseAbs().maxCoeff(), 0.0);
      EXPECT_EQ(f.q.C.row(r + 1).cwiseAbs().maxCoeff(), 0.0);
      continue;
    }
    const State z = f.ref.z[k] + zt.segment<6>(6 * (k - 1));
    const double psi = f.ref.z[k][kPsi];
    const double px = lead.x_m + k * kDt * lead.speed_mps;
    const double gap = std::cos(psi) * (px - z[kX]) + std::sin(psi) * (0.0 - z[kY]);
    const double margin = f.s.distance_margin_m;
    EXPECT_NEAR(v(r) - f.q.l_c(r), gap - f.s.min_distance_m - margin, 1e-9) << k;
    EXPECT_NEAR(v(r + 1) - f.q.l_c(r + 1),
                gap - f.s.headway_s * z[kVx] - f.s.standstill_distance_m - margin, 1e-9)
        << k;
    if (k == 10) {
      const int rt = f.l.terminalRow(0);
      const double vp = lead.speed_mps * std::cos(psi);  // along the reference heading
      EXPECT_NEAR(v(rt) - f.q.l_c(rt),
                  gap - f.s.terminal_closing_time_s * (z[kVx] - vp) - f.s.min_distance_m - margin,
                  1e-9);
    }
  }
  // The second vehicle slot was never used: free and zero.
  for (int r = f.l.distanceRow(1, 1); r < f.l.m; ++r) {
    EXPECT_EQ(f.q.l_c(r), -kInf);
    EXPECT_EQ(f.q.C.row(r).cwiseAbs().maxCoeff(), 0.0);
  }
  // The vehicle falls behind us: every distance row free and zero.
  lead.x_m = -30.0;
  EXPECT_EQ(distanceRows(f.s, f.in, f.l, f.cd, f.plan, half, written, f.q), 0);
  for (int r = f.l.row_dist; r < f.l.m; ++r) {
    EXPECT_EQ(f.q.l_c(r), -kInf);
    EXPECT_EQ(f.q.C.row(r).cwiseAbs().maxCoeff(), 0.0) << r;
  }
}

// The warm start moves each block's step i+1 to step i; the last step keeps its own.
TEST(MpcStages, ShiftWorkingSetMovesEachBlockByOneStep) {
  const QpLayout l = QpLayout::make(4, 1);
  qp::WorkingSet prev(l.n, l.m), out(l.n, l.m);
  for (int i = 0; i < l.n; ++i)
    prev.bounds[i] = i % 3 == 0 ? qp::ActiveSide::kLower : qp::ActiveSide::kInactive;
  for (int i = 0; i < l.m; ++i)
    prev.rows[i] = i % 5 == 0 ? qp::ActiveSide::kUpper : qp::ActiveSide::kInactive;
  shiftWorkingSet(l, prev, out);
  for (int k = 0; k < 4; ++k) {
    const int from = std::min(k + 1, 3);
    for (int j = 0; j < 2; ++j) EXPECT_EQ(out.bounds[2 * k + j], prev.bounds[2 * from + j]);
    for (int j = 0; j < 12; ++j)
      EXPECT_EQ(out.rows[l.row_state + 12 * k + j], prev.rows[l.row_state + 12 * from + j]);
    for (int j = 0; j < 2; ++j)
      EXPECT_EQ(out.rows[l.distanceRow(0, k + 1) + j], prev.rows[l.distanceRow(0, from + 1) + j]);
  }
  for (int i = l.nu; i < l.n; ++i) EXPECT_EQ(out.bounds[i], prev.bounds[i]);
  EXPECT_EQ(out.rows[l.terminalRow(0)], prev.rows[l.terminalRow(0)]);
}

// solve: the warm-started solution of a step's QP equals the cold one.
TEST(MpcStages, SolveWarmEqualsCold) {
  Fixture f(12, 8);
  f.in.z0[kY] += 0.4;  // soft bounds active
  f.condense();
  condenseCost(f.s, f.in, f.lin, f.cd, f.q);
  for (int s = 0; s < kNumSlacks; ++s) {
    f.q.H(f.l.nu + s, f.l.nu + s) = 2.0 * f.s.slack_weight_quadratic;
    f.q.f(f.l.nu + s) = f.s.slack_weight_linear;
    f.q.l(f.l.nu + s) = 0.0;
  }
  inputBounds(f.s, f.in, f.l, f.q);
  stateErrorRows(f.s, f.in, f.l, f.cd, f.q);
  qp::QpSolver solver(f.l.n, 0, f.l.m, f.s.qp);
  qp::WorkingSet ws(f.l.n, f.l.m);
  const Eigen::VectorXd cold = solve(f.l, solver, f.q, false, false, ws).x;
  ASSERT_EQ(solver.result().status, qp::QpStatus::kSolved);
  for (const bool shift : {true, false}) {
    const auto& warm = solve(f.l, solver, f.q, true, shift, ws);
    ASSERT_EQ(warm.status, qp::QpStatus::kSolved);
    EXPECT_LT((warm.x - cold).cwiseAbs().maxCoeff(), 1e-9);
  }
}

// unpack of a planted solution: u = u~ + u_ref, z = z_ref + Gamma u~ + e, the slacks, and the
// activity counts from the multipliers.
TEST(MpcStages, UnpackPlantedSolution) {
  Fixture f(5, 8);
  f.condense();
  qp::QpResult r;
  r.x = Eigen::VectorXd::LinSpaced(f.l.n, 0.0, 0.1);
  r.y_c = Eigen::VectorXd::Zero(f.l.m);
  r.y_bounds = Eigen::VectorXd::Zero(f.l.n);
  r.y_c(f.l.row_state) = 1.0;
  r.y_c(f.l.distanceRow(0, 3)) = 2.0;
  r.y_bounds(1) = -1.0;
  r.objective = 4.5;
  MpcResult out;
  out.z_pred.assign(6, State::Zero());
  out.u_pred.assign(5, Input::Zero());
  unpack(f.l, f.in, f.cd, r, out);
  EXPECT_EQ(out.status, MpcStatus::kOptimal);
  EXPECT_TRUE(out.diagnostics_valid);
  EXPECT_EQ(out.objective, 4.5);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(out.u_pred[i], Input(r.x.segment<2>(2 * i) + f.ref.u[i]));
  EXPECT_EQ(out.u, out.u_pred[0]);
  const Eigen::VectorXd zt = f.cd.Gamma * r.x.head(f.l.nu) + f.cd.e;
  for (int k = 1; k <= 5; ++k)
    EXPECT_LT((out.z_pred[k] - f.ref.z[k] - zt.segment<6>(6 * (k - 1))).cwiseAbs().maxCoeff(),
              1e-12);
  EXPECT_EQ(out.state_slack, State(r.x.segment<6>(f.l.nu)));
  EXPECT_EQ(out.lateral_accel_slack, r.x(f.l.nu + 6));
  EXPECT_EQ(out.active_constraints, 3);
  EXPECT_TRUE(out.distance_constraint_binding);
}

}  // namespace
}  // namespace truckmpc::mpc::detail
