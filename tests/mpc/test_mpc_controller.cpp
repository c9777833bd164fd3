// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// The LTV-MPC against independent references: exact tracking of a consistent reference, the
// closed-form LQ solution, a brute-force forward simulation of the linear prediction, and the
// binding of each constraint family.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <new>
#include <sstream>
#include <stdexcept>
#include <string>

#include "mpc/mpc_test_util.hpp"
#include "truckmpc/mpc/mpc_controller.hpp"
#include "truckmpc/qp/qps_file.hpp"
#include "truckmpc/vehicle/vehicle_file.hpp"

// Counts every operator new and malloc (Eigen uses malloc) of the process.
#include "support/alloc_counter.hpp"

namespace truckmpc::mpc {
namespace {

using testing::makeConsistentReference;

constexpr double kDt = 0.05;

MpcInput window(const testing::ConsistentReference& ref, int k, int H, const State& z0,
                const Input& u_prev) {
  MpcInput in;
  in.z0 = z0;
  in.z_ref = std::span<const State>(ref.z).subspan(k, H + 1);
  in.u_ref = std::span<const Input>(ref.u).subspan(k, H + 1);
  in.u_prev = u_prev;
  return in;
}

TEST(MpcController, TracksConsistentReferenceExactly) {
  const auto params = vehicle::loadDefaultTruck();
  const vehicle::BicycleModel plant(params);
  MpcSettings s;
  s.prediction_substeps = 1;     // the prediction is then the plant itself (one Euler step)
  s.rate_weight_diag.setZero();  // a smoothness cost on u would trade exactness for smoothness
  MpcController mpc(params, s);
  const auto ref = makeConsistentReference(plant, 600, kDt, 10.0, 0.2, 0.03);
  State z = ref.z[0];
  Input u_prev = ref.u[0];
  double worst = 0.0;
  for (int k = 0; k + s.horizon + 1 < 600; ++k) {
    const auto& r = mpc.step(window(ref, k, s.horizon, z, u_prev));
    ASSERT_EQ(r.status, MpcStatus::kOptimal) << k;
    EXPECT_LT(r.state_slack.cwiseAbs().maxCoeff(), 1e-9);
    z = plant.step(z, r.u, kDt);
    u_prev = r.u;
    worst = std::max(worst, (z - ref.z[k + 1]).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, 1e-8);
}

TEST(MpcController, WithoutActiveConstraintsEqualsLqAndBruteForceCondensing) {
  const auto params = vehicle::loadDefaultTruck();
  const vehicle::BicycleModel model(params);
  MpcSettings s;
  s.horizon = 10;
  s.prediction_substeps = 1;  // compared with one Euler step of the model below
  MpcController mpc(params, s);
  const auto ref = makeConsistentReference(model, 40, kDt, 10.0, 0.1, 0.02);
  State z0 = ref.z[0];
  z0[kY] += 0.02;  // a small error: no constraint becomes active
  z0[kVx] += 0.05;
  const auto& r = mpc.step(window(ref, 0, s.horizon, z0, ref.u[0]));
  ASSERT_EQ(r.status, MpcStatus::kOptimal);
  // Only the slack lower bounds eps >= 0: 6 state errors, a_y, and the safety layer's comfort
  // deceleration, safety and one safe distance per vehicle slot.
  ASSERT_EQ(r.active_constraints, 7 + 2 + s.max_vehicles);

  // Brute force: simulate the linear error model column by column.
  const int H = s.horizon, nu = 2 * H;
  std::vector<StateMatrix> A(H);
  std::vector<InputMatrix> B(H);
  std::vector<State> c(H);
  for (int i = 0; i < H; ++i) {
    const State zn = model.stepWithJacobians(ref.z[i], ref.u[i], kDt, A[i], B[i]);
    c[i] = zn - ref.z[i + 1];
  }
  auto simulate = [&](const Eigen::VectorXd& ut, const State& zt0, bool affine) {
    Eigen::VectorXd out(6 * H);
    State zt = zt0;
    for (int i = 0; i < H; ++i) {
      zt = A[i] * zt + B[i] * ut.segment<2>(2 * i) + (affine ? c[i] : State::Zero());
      out.segment<6>(6 * i) = zt;
    }
    return out;
  };
  State zt0 = z0 - ref.z[0];
  Eigen::MatrixXd Gamma(6 * H, nu);
  for (int j = 0; j < nu; ++j)
    Gamma.col(j) = simulate(Eigen::VectorXd::Unit(nu, j), State::Zero(), false);
  const Eigen::VectorXd e = simulate(Eigen::VectorXd::Zero(nu), zt0, true);
  EXPECT_LT((Gamma - mpc.predictionMatrix()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((e - mpc.freeResponse()).cwiseAbs().maxCoeff(), 1e-12);
  // A random input sequence: condensed prediction = forward simulation.
  const Eigen::VectorXd ut = Eigen::VectorXd::Random(nu) * 0.1;
  EXPECT_LT((mpc.predictionMatrix() * ut + mpc.freeResponse() - simulate(ut, zt0, true))
                .cwiseAbs()
                .maxCoeff(),
            1e-12);

  Eigen::VectorXd qbar(6 * H), rbar(nu);
  for (int i = 0; i < H; ++i) qbar.segment<6>(6 * i) = i == H - 1 ? s.qf_diag : s.q_diag;
  for (int i = 0; i < H; ++i) rbar.segment<2>(2 * i) = s.r_diag;
  // The input-change cost sum (u_i - u_{i-1})' R_d (u_i - u_{i-1}), u_{-1} = u_prev: D u~ + d.
  Eigen::MatrixXd D = Eigen::MatrixXd::Zero(nu, nu);
  Eigen::VectorXd dvec(nu), rdbar(nu);
  const Input u_prev = ref.u[0];
  for (int i = 0; i < H; ++i) {
    D.block<2, 2>(2 * i, 2 * i).setIdentity();
    if (i > 0) D.block<2, 2>(2 * i, 2 * (i - 1)) = -Eigen::Matrix2d::Identity();
    dvec.segment<2>(2 * i) = i == 0 ? Input(ref.u[0] - u_prev) : Input(ref.u[i] - ref.u[i - 1]);
    rdbar.segment<2>(2 * i) = s.rate_weight_diag;
  }
  const Eigen::MatrixXd Hq =
      2.0 * (Gamma.transpose() * qbar.asDiagonal() * Gamma + Eigen::MatrixXd(rbar.asDiagonal()) +
             D.transpose() * rdbar.asDiagonal() * D);
  const Eigen::VectorXd fq =
      2.0 * (Gamma.transpose() * qbar.asDiagonal() * e + D.transpose() * rdbar.asDiagonal() * dvec);
  EXPECT_GT(s.rate_weight_diag.maxCoeff(),
            0.0);  // the default input-change cost is part of the check
  EXPECT_LT(
      (Hq - mpc.lastQp().H.topLeftCorner(nu, nu)).cwiseAbs().maxCoeff() / Hq.cwiseAbs().maxCoeff(),
      1e-12);
  EXPECT_LT((fq - mpc.lastQp().f.head(nu)).cwiseAbs().maxCoeff() /
                std::max(1.0, fq.cwiseAbs().maxCoeff()),
            1e-12);
  const Eigen::VectorXd lq = -Hq.llt().solve(fq);
  for (int i = 0; i < H; ++i) {
    EXPECT_NEAR(r.u_pred[i][kAccel], lq(2 * i) + ref.u[i][kAccel], 1e-9);
    EXPECT_NEAR(r.u_pred[i][kSteer], lq(2 * i + 1) + ref.u[i][kSteer], 1e-9);
  }
}

TEST(MpcController, AccelerationBoundBinds) {
  const auto params = vehicle::loadDefaultTruck();
  const vehicle::BicycleModel model(params);
  MpcSettings s;
  MpcController mpc(params, s);
  testing::ConsistentReference ref;
  State z = State::Zero();
  z[kVx] = 5.0;
  for (int i = 0; i < 40; ++i) {  // the reference demands 2 m/s^2
    ref.z.push_back(z);
    ref.u.push_back(Input(2.0, 0.0));
    z = model.step(z, Input(2.0, 0.0), kDt);
  }
  const auto& r = mpc.step(window(ref, 0, s.horizon, ref.z[0], Input(1.0, 0.0)));
  ASSERT_EQ(r.status, MpcStatus::kOptimal);
  EXPECT_NEAR(r.u[kAccel], 1.0, 1e-9);
  for (const auto& u : r.u_pred) EXPECT_LE(u[kAccel], 1.0 + 1e-9);
}

// A consistent reference whose steering steps from 0 to 0.3 rad at once: only a rate-limited
// ramp of max_step per step can follow it; the first step is max_step and no step exceeds it.
void expectSteeringRampOf(const vehicle::VehicleParams& params, double max_step) {
  const vehicle::BicycleModel model(params);
  MpcSettings s;
  s.lateral_accel_limit = false;
  s.rate_weight_diag.setZero();  // the hard rate limit alone decides the first step
  MpcController mpc(params, s);
  testing::ConsistentReference ref;
  State z = State::Zero();
  z[kVx] = 10.0;
  for (int i = 0; i < 40; ++i) {
    ref.z.push_back(z);
    ref.u.push_back(Input(0.0, 0.3));
    z = model.step(z, Input(0.0, 0.3), kDt);
  }
  const auto& r = mpc.step(window(ref, 0, s.horizon, ref.z[0], Input::Zero()));
  ASSERT_EQ(r.status, MpcStatus::kOptimal);
  EXPECT_NEAR(r.u[kSteer], max_step, 1e-9);
  double prev = 0.0;
  for (const auto& u : r.u_pred) {
    EXPECT_LE(std::abs(u[kSteer] - prev), max_step + 1e-9);
    prev = u[kSteer];
  }
}

// The settings' 3 rad/s: 0.15 rad per step.
TEST(MpcController, SteeringStepIsRateLimited) {
  expectSteeringRampOf(vehicle::loadDefaultTruck(), MpcSettings{}.steer_rate_max_rad_s * kDt);
}

// A vehicle's steering actuator bounds the commanded rate: with rate_limit_rad_s = 0.35 the
// controller steps by at most 0.35 rad/s * T_s, not by the settings' 3 rad/s (the command the
// actuator cannot follow is a prediction the truck does not get).
TEST(MpcController, NeverCommandsFasterThanTheVehiclesSteeringActuator) {
  auto params = vehicle::loadDefaultTruck();
  params.steering.rate_limit_rad_s = 0.35;
  EXPECT_EQ(MpcController(params, MpcSettings{}).settings().steer_rate_max_rad_s, 0.35);
  expectSteeringRampOf(params, 0.35 * kDt);
}

// Issue 13 item 1: the steering step under the zero-order hold spends the a_y budget. From 3.5 m
// off a straight path at 10 m/s (v_y = yaw rate = 0, so the steady a_y v_x psi_dot is zero at the
// step) the first step's jump of v_y_dot, p g |delta_0 - delta_prev|, is what the a_y row bounds:
// g = d v_y_dot / d delta of the bicycle model (table 5.1 tyres: 17.7 per rad), p = 1 -
// exp(-v_x T_s / sigma) the share of it the tyre relaxation lets through in one hold (0.565).
// The rate limit is raised to 20 rad/s so that the budget, 2 / (p g) = 0.200 rad, binds before
// it (at 3 rad/s the rate limit's 0.15 rad would decide). Without the step term the steady row
// lets the first step go far beyond the budget.
TEST(MpcController, FirstSteeringStepStaysWithinTheLateralAccelBudget) {
  const auto params = vehicle::loadDefaultTruck();
  ASSERT_GT(params.tyre.relaxation_length_m, 0.0);
  ASSERT_EQ(params.steering.time_constant_s, 0.0);
  const vehicle::BicycleModel model(params);
  testing::ConsistentReference ref;
  State z = State::Zero();
  z[kVx] = 10.0;
  for (int i = 0; i < 40; ++i) {
    ref.z.push_back(z);
    ref.u.push_back(Input::Zero());
    z = model.step(z, Input::Zero(), kDt);
  }
  State z0 = ref.z[0];
  z0[kY] = 3.5;
  StateMatrix A;
  InputMatrix B;
  model.jacobians(ref.z[0], Input::Zero(), A, B);
  const double p = 1.0 - std::exp(-10.0 * kDt / params.tyre.relaxation_length_m);
  const double budget_rad = 2.0 / (p * B(kVy, kSteer));
  auto first_steer = [&](const MpcSettings& s) {
    MpcController mpc(params, s);
    const auto& r = mpc.step(window(ref, 0, s.horizon, z0, Input::Zero()));
    EXPECT_EQ(r.status, MpcStatus::kOptimal);
    return r.u[kSteer];
  };
  MpcSettings s;  // the defaults: the complete a_y at 10 m/s
  s.steer_rate_max_rad_s = 20.0;
  ASSERT_GT(s.steer_rate_max_rad_s * s.dt_s, 2.0 * budget_rad);
  MpcSettings steady = s;  // the steady row at 10 m/s (the blend of 10-14 m/s)
  steady.lateral_accel_transient_from_mps = 10.0;
  steady.lateral_accel_transient_full_mps = 14.0;
  for (const MpcSettings& c : {s, steady}) {
    EXPECT_NEAR(first_steer(c), -budget_rad, 1e-3 * budget_rad);  // the budget binds
  }
  // The contrast: the steady row without the step term lets the first step exceed it.
  steady.lateral_accel_steering_step = false;
  EXPECT_LT(first_steer(steady), -2.0 * budget_rad);
}

TEST(MpcController, NeverPredictedCloserThanSafeDistanceToSlowerVehicle) {
  const auto params = vehicle::loadDefaultTruck();
  const vehicle::BicycleModel plant(params);
  MpcSettings s;
  MpcController mpc(params, s);
  const int steps = 1400;
  const auto ref = makeConsistentReference(plant, steps + s.horizon + 2, kDt, 10.0, 0.0, 0.0);
  State z = ref.z[0];
  Input u_prev = ref.u[0];
  OtherVehicle lead;
  lead.x_m = 45.0;
  lead.speed_mps = 9.0;
  double min_margin = 1e9;
  bool ever_constrained = false;
  for (int k = 0; k < steps; ++k) {
    MpcInput in = window(ref, k, s.horizon, z, u_prev);
    in.vehicles = std::span<const OtherVehicle>(&lead, 1);
    const auto& r = mpc.step(in);
    ASSERT_EQ(r.status, MpcStatus::kOptimal) << k;
    ever_constrained |= r.distance_constraint_active;
    for (int i = 1; i <= s.horizon; ++i) {
      const double gap = lead.x_m + i * kDt * lead.speed_mps - r.z_pred[i][kX];
      const double d_safe =
          std::max(s.min_distance_m, s.headway_s * r.z_pred[i][kVx] + s.standstill_distance_m);
      min_margin = std::min(min_margin, gap - d_safe);
    }
    z = plant.step(z, r.u, kDt);
    u_prev = r.u;
    lead.x_m += kDt * lead.speed_mps;
    const double gap_now = lead.x_m - z[kX];
    ASSERT_GE(gap_now,
              std::max(s.min_distance_m, s.headway_s * z[kVx] + s.standstill_distance_m) - 1e-6)
        << k;
  }
  EXPECT_TRUE(ever_constrained);
  EXPECT_GE(min_margin, -1e-6);
  EXPECT_NEAR(z[kVx], 9.0, 0.05);  // it ends up following at the lead's speed
}

// The thesis' formulation (no safety layer): a hard safe distance that cannot be met makes the
// QP infeasible and the fallback brakes.
TEST(MpcController, InfeasibleDistanceTriggersFallback) {
  const auto params = vehicle::loadDefaultTruck();
  const vehicle::BicycleModel model(params);
  MpcSettings s;
  s.emergency_braking = false;
  MpcController mpc(params, s);
  const auto ref = makeConsistentReference(model, 40, kDt, 10.0, 0.0, 0.0);
  OtherVehicle stopped;
  stopped.x_m = 8.0;  // well inside the 20 m minimum distance, standing still
  MpcInput in = window(ref, 0, s.horizon, ref.z[0], Input::Zero());
  in.vehicles = std::span<const OtherVehicle>(&stopped, 1);
  const auto& r = mpc.step(in);
  EXPECT_EQ(r.status, MpcStatus::kFallback);
  EXPECT_TRUE(r.fallback);
  EXPECT_EQ(r.qp_status, qp::QpStatus::kInfeasible);
  EXPECT_TRUE(r.u.allFinite());
  EXPECT_LT(r.u[kAccel], 0.0);
  EXPECT_GE(r.u[kAccel], -s.emergency_decel_mps2);
}

TEST(MpcController, NanStateGivesInvalidInputAndFiniteCommand) {
  const auto params = vehicle::loadDefaultTruck();
  const vehicle::BicycleModel model(params);
  MpcSettings s;
  MpcController mpc(params, s);
  const auto ref = makeConsistentReference(model, 40, kDt, 10.0, 0.0, 0.0);
  State z0 = ref.z[0];
  z0[kY] = std::nan("");
  const auto& r = mpc.step(window(ref, 0, s.horizon, z0, Input::Zero()));
  EXPECT_EQ(r.status, MpcStatus::kInvalidInput);
  EXPECT_TRUE(r.u.allFinite());
}

// From the first (cold) step on, through optimal steps with active constraints, infeasible QPs
// (the fallback and its prediction) and invalid input: no heap allocation.
// Both formulations: the safety layer (the default; a blocking vehicle 8 m ahead is an emergency,
// braked for without a fallback) and the thesis' (its QP is infeasible then: the fallback path).
TEST(MpcController, StepAllocatesNothingAfterSetup) {
  if (!kCountingAllocations) GTEST_SKIP() << "built with TRUCKMPC_COUNT_ALLOCATIONS=OFF";
  const auto params = vehicle::loadDefaultTruck();
  const vehicle::BicycleModel plant(params);
  for (const bool safety_layer : {true, false}) {
    MpcSettings s;
    s.emergency_braking = safety_layer;
    MpcController mpc(params, s);
    const auto ref = makeConsistentReference(plant, 200, kDt, 10.0, 0.2, 0.05);
    OtherVehicle lead;
    lead.x_m = 30.0;
    lead.speed_mps = 9.0;
    OtherVehicle blocking;  // standing 8 m ahead for four steps
    State z = ref.z[0];
    z[kY] += 0.5;  // start off the path: slacks and several constraints become active
    Input u_prev = Input::Zero();
    int fallbacks = 0, invalid = 0, emergency = 0;
    g_allocations = 0;
    g_counting = true;
    for (int k = 0; k < 150; ++k) {
      MpcInput in = window(ref, k, s.horizon, z, u_prev);
      std::array<OtherVehicle, 2> others{lead, blocking};
      const bool block = k >= 60 && k < 64;
      others[1].x_m = z[kX] + 8.0;
      others[1].y_m = z[kY];
      in.vehicles = std::span<const OtherVehicle>(others.data(), block ? 2 : 1);
      State bad = z;
      if (k == 90) {
        bad[kVx] = std::nan("");
        in.z0 = bad;
      }
      const auto& r = mpc.step(in);
      fallbacks += r.status == MpcStatus::kFallback;
      invalid += r.status == MpcStatus::kInvalidInput;
      emergency += r.emergency_braking;
      z = plant.step(z, r.u, kDt);
      u_prev = r.u;
      lead.x_m += kDt * lead.speed_mps;
    }
    g_counting = false;
    EXPECT_EQ(g_allocations.load(), 0) << safety_layer;
    EXPECT_EQ(fallbacks, safety_layer ? 0 : 4);
    EXPECT_EQ(invalid, 1);
    if (safety_layer) {
      EXPECT_GT(emergency, 0);  // the blocking vehicle was braked for
    }
  }
}

// Several fallback steps in a row follow the last optimal plan shifted by one step each, and
// once it has run out hold its last steering (docs/controller.md, "Infeasible QP, bad input").
TEST(MpcFallback, ConsecutiveFallbacksFollowTheShiftedPlan) {
  const auto params = vehicle::loadDefaultTruck();
  const vehicle::BicycleModel model(params);
  MpcSettings s;
  s.emergency_braking = false;  // the thesis' hard safe distance: infeasible QPs below
  MpcController mpc(params, s);
  const int H = s.horizon;
  const auto ref = makeConsistentReference(model, 80, kDt, 10.0, 0.0, 0.05);
  State z = ref.z[0];
  Input u_prev = ref.u[0];
  int k = 0;
  for (; k < 5; ++k) {
    const auto& r = mpc.step(window(ref, k, H, z, u_prev));
    ASSERT_EQ(r.status, MpcStatus::kOptimal);
    z = model.step(z, r.u, kDt);
    u_prev = r.u;
  }
  const auto& last = mpc.step(window(ref, k, H, z, u_prev));
  ASSERT_EQ(last.status, MpcStatus::kOptimal);
  const std::vector<Input> plan = last.u_pred;
  // The plan's steering changes from step to step: a held steering is told apart from it.
  ASSERT_GT(std::abs(plan[3][kSteer] - plan[1][kSteer]), 1e-4);
  OtherVehicle stopped;  // 8 m ahead, standing: every QP from now on is infeasible
  stopped.x_m = z[kX] + 8.0;
  stopped.y_m = z[kY];
  for (int j = 1; j <= H + 3; ++j) {
    MpcInput in = window(ref, k, H, z, last.u);
    in.vehicles = std::span<const OtherVehicle>(&stopped, 1);
    const auto& r = mpc.step(in);
    ASSERT_EQ(r.status, MpcStatus::kFallback) << j;
    const double expected = plan[std::min(j, H - 1)][kSteer];
    EXPECT_NEAR(r.u[kSteer], expected, 1e-12) << "fallback step " << j;
  }
}

// A fallback step reports no QP diagnostics: NaN objective and slacks, and a prediction that is
// the fallback's own (the prediction model driven by the fallback inputs), not the last plan.
TEST(MpcFallback, DiagnosticsAreThoseOfTheFallback) {
  const auto params = vehicle::loadDefaultTruck();
  const vehicle::BicycleModel model(params);
  MpcSettings s;
  s.emergency_braking = false;  // the thesis' hard safe distance: an infeasible QP below
  MpcController mpc(params, s);
  const int H = s.horizon;
  const auto ref = makeConsistentReference(model, 80, kDt, 10.0, 0.0, 0.05);
  EXPECT_EQ(mpc.result().status, MpcStatus::kNotRun);  // before the first step
  EXPECT_STREQ(toString(mpc.result().status), "not_run");
  EXPECT_FALSE(mpc.result().diagnostics_valid);
  EXPECT_TRUE(std::isnan(mpc.result().objective));
  EXPECT_EQ(mpc.result().u, Input::Zero());
  const auto& opt = mpc.step(window(ref, 0, H, ref.z[0], ref.u[0]));
  ASSERT_EQ(opt.status, MpcStatus::kOptimal);
  EXPECT_TRUE(opt.diagnostics_valid);
  EXPECT_TRUE(std::isfinite(opt.objective));
  const State z_opt_end = opt.z_pred[H];
  const Input u_opt = opt.u;
  OtherVehicle stopped;
  stopped.x_m = ref.z[1][kX] + 8.0;
  MpcInput in = window(ref, 1, H, ref.z[1], u_opt);
  in.vehicles = std::span<const OtherVehicle>(&stopped, 1);
  const auto& r = mpc.step(in);
  ASSERT_EQ(r.status, MpcStatus::kFallback);
  EXPECT_FALSE(r.diagnostics_valid);
  EXPECT_TRUE(std::isnan(r.objective));
  EXPECT_TRUE(std::isnan(r.state_slack[kX]));
  EXPECT_TRUE(std::isnan(r.lateral_accel_slack));
  EXPECT_EQ(r.active_constraints, 0);
  EXPECT_FALSE(r.distance_constraint_binding);
  // The prediction: z_0 = the measured state, then 8 Euler sub-steps of the bicycle model per
  // T_s (the configured prediction) with the fallback inputs, which brake at the jerk limit.
  EXPECT_EQ(r.z_pred[0], in.z0);
  EXPECT_NE(r.z_pred[H], z_opt_end);
  State zp = in.z0;
  // Never accelerating: from min(a, 0), at most the thesis' a_min without the safety layer.
  double a = std::min(u_opt[kAccel], 0.0);
  for (int i = 0; i < H; ++i) {
    a = std::max(a - s.jerk_max_mps3 * kDt, s.accel_min_mps2);
    EXPECT_NEAR(r.u_pred[i][kAccel], a, 1e-12) << i;
    const double h = kDt / s.prediction_substeps;
    for (int n = 0; n < s.prediction_substeps; ++n) zp += h * model.derivative(zp, r.u_pred[i]);
    EXPECT_LT((r.z_pred[i + 1] - zp).cwiseAbs().maxCoeff(), 1e-9) << i;
  }
  EXPECT_EQ(r.u, r.u_pred[0]);
  // Invalid input: no prediction at all.
  State bad = ref.z[2];
  bad[kY] = std::nan("");
  const auto& ri = mpc.step(window(ref, 2, H, bad, r.u));
  ASSERT_EQ(ri.status, MpcStatus::kInvalidInput);
  EXPECT_FALSE(ri.diagnostics_valid);
  EXPECT_TRUE(ri.u.allFinite());
  EXPECT_TRUE(std::isnan(ri.objective));
  EXPECT_TRUE(std::isnan(ri.z_pred[H][kX]));
}

// Rows of vehicles that are no longer constrained are zeroed, not left with the coefficients of
// an earlier step: every row of the QP (as --dump-qp writes it) whose bounds are both infinite is
// zero.
TEST(MpcController, NoStaleDistanceRowsAfterAVehicleLeaves) {
  const auto params = vehicle::loadDefaultTruck();
  const vehicle::BicycleModel plant(params);
  MpcSettings s;
  MpcController mpc(params, s);
  const int H = s.horizon;
  const auto ref = makeConsistentReference(plant, 120, kDt, 10.0, 0.0, 0.0);
  OtherVehicle lead;
  lead.x_m = 30.0;
  lead.speed_mps = 9.0;
  State z = ref.z[0];
  Input u_prev = ref.u[0];
  auto freeRowsAreZero = [](const qp::QpProblem& p) {
    int stale = 0;
    for (int i = 0; i < p.C.rows(); ++i) {
      if (std::isinf(p.l_c(i)) && p.l_c(i) < 0 && std::isinf(p.u_c(i)) && p.u_c(i) > 0 &&
          p.C.row(i).cwiseAbs().maxCoeff() != 0.0)
        ++stale;
    }
    return stale;
  };
  for (int k = 0; k < 60; ++k) {
    MpcInput in = window(ref, k, H, z, u_prev);
    const bool present = k < 30;  // the lead leaves (e.g. turns off) at k = 30
    if (present) in.vehicles = std::span<const OtherVehicle>(&lead, 1);
    const auto& r = mpc.step(in);
    ASSERT_EQ(r.status, MpcStatus::kOptimal) << k;
    if (present) {
      ASSERT_TRUE(r.distance_constraint_active) << k;
    } else {
      EXPECT_EQ(r.constrained_vehicles, 0);
      EXPECT_EQ(freeRowsAreZero(mpc.lastQp()), 0) << k;
    }
    z = plant.step(z, r.u, kDt);
    u_prev = r.u;
    lead.x_m += kDt * lead.speed_mps;
  }
  // The dumped file, read back.
  std::stringstream qps;
  qp::writeQps(qps, mpc.lastQp());
  const qp::QpsModel back = qp::parseQps(qps);
  ASSERT_EQ(back.problem.C.rows(), mpc.numQpRows());
  EXPECT_EQ(freeRowsAreZero(back.problem), 0);
}

TEST(MpcSettings, BadSettingsAreNamed) {
  auto message = [](auto mutate) {
    MpcSettings s;
    mutate(s);
    try {
      s.validate();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message([](MpcSettings& s) { s.horizon = 0; }).find("horizon"), std::string::npos);
  EXPECT_NE(message([](MpcSettings& s) { s.r_diag[1] = 0.0; }).find("r_diag"), std::string::npos);
  EXPECT_NE(message([](MpcSettings& s) { s.q_diag[2] = -1.0; }).find("q_diag"), std::string::npos);
  EXPECT_NE(message([](MpcSettings& s) { s.dt_s = std::nan(""); }).find("dt_s"), std::string::npos);
  EXPECT_EQ(message([](MpcSettings&) {}), "");
}

// The policy for the QP statuses: an inaccurate solution is applied only when its constraints
// hold to the solver's primal tolerance.
TEST(MpcController, QpResultUsable) {
  qp::QpSettings s;
  qp::QpResult r;
  r.x = Eigen::VectorXd::Zero(3);
  EXPECT_FALSE(qpResultUsable(r, s));  // a fresh result: not solved
  r.status = qp::QpStatus::kSolved;
  EXPECT_TRUE(qpResultUsable(r, s));
  r.status = qp::QpStatus::kSolvedInaccurate;
  r.primal_residual = 0.5 * s.primal_tolerance;  // only the stationarity is off
  EXPECT_TRUE(qpResultUsable(r, s));
  r.primal_residual = 10.0 * s.primal_tolerance;
  EXPECT_FALSE(qpResultUsable(r, s));
  for (qp::QpStatus st :
       {qp::QpStatus::kInfeasible, qp::QpStatus::kIterationLimit, qp::QpStatus::kNumericalError,
        qp::QpStatus::kInvalidInput, qp::QpStatus::kUnbounded, qp::QpStatus::kTimeLimit}) {
    r.status = st;
    r.primal_residual = 0.0;
    EXPECT_FALSE(qpResultUsable(r, s)) << qp::toString(st);
  }
  r.status = qp::QpStatus::kSolved;
  r.x[1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(qpResultUsable(r, s));
}

}  // namespace
}  // namespace truckmpc::mpc

TEST(MpcSettingsRanges, OneDefinitionWithTheScenarioLoader) {
  // The scenario loader allowed steer_max_rad <= 1.2 and dt_s >= 1e-3 while validate() took any
  // steering below 1.5 and any positive dt: now the loader defers to validate().
  truckmpc::mpc::MpcSettings s;
  s.steer_max_rad = 1.3;
  EXPECT_THROW(s.validate(), std::invalid_argument);
  s = truckmpc::mpc::MpcSettings{};
  s.dt_s = 5e-4;
  EXPECT_THROW(s.validate(), std::invalid_argument);
  s = truckmpc::mpc::MpcSettings{};
  s.r_diag(1) = 0.0;
  try {
    s.validate("controller.");
    FAIL() << "R = 0 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'controller.r_diag[1]' = 0"), std::string::npos)
        << e.what();
  }
  EXPECT_NO_THROW(truckmpc::mpc::MpcSettings{}.validate());
}
