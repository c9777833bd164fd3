// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#pragma once

// The stages of one MPC step (docs/controller.md, "Stages"), as free functions on explicit data
// so that each is tested on its own (tests/mpc/test_mpc_stages.cpp):
//   linearise -> condensePrediction, condenseCost -> inputBounds, inputRateRows, stateErrorRows,
//   lateralAccelRows, distanceRows -> solve -> unpack.
// All of them are noexcept and allocate nothing: every buffer is sized by the caller (see
// MpcController's constructor).

#include <cstdint>
#include <span>
#include <vector>

#include "truckmpc/mpc/mpc_controller.hpp"
#include "truckmpc/mpc/prediction_model.hpp"
#include "truckmpc/qp/qp_solver.hpp"

namespace truckmpc::mpc::detail {

inline constexpr int kNumSlacks = kNumStates + 1;  // one per state component, one for a_y

/// Variables and rows of the condensed QP. Variables: u~_0..u~_{H-1} (nu = 2H), then the slacks
/// eps_s (6), eps_ay, and the safety layer's eps_dec (comfort deceleration), eps_safety
/// (collision gap, terminal set, v_x >= 0) and one eps_d per vehicle (safe distance). Rows: input
/// rates (2H), state errors (2 per component and step, upper then lower), a_y (upper, lower per
/// step), longitudinal (comfort deceleration, v_x >= 0, per step), and per vehicle 3 rows per step
/// (d_min, headway, collision) plus the terminal closing-speed and braking rows.
struct QpLayout {
  int H = 0, nu = 0, n = 0, m = 0, max_vehicles = 0;
  int row_rate = 0, row_state = 0, row_ay = 0, row_long = 0, row_dist = 0;
  static QpLayout make(int horizon, int max_vehicles) noexcept;
  int slackDecel() const noexcept { return nu + kNumSlacks; }
  int slackSafety() const noexcept { return nu + kNumSlacks + 1; }
  int slackDistance(int v) const noexcept { return nu + kNumSlacks + 2 + v; }
  int distanceRowsPerVehicle() const noexcept { return 3 * H + 2; }
  /// First (d_min) row of vehicle v at predicted step k = 1..H; the headway and the collision
  /// rows follow it.
  int distanceRow(int v, int k) const noexcept {
    return row_dist + distanceRowsPerVehicle() * v + 3 * (k - 1);
  }
  int terminalRow(int v) const noexcept { return row_dist + distanceRowsPerVehicle() * v + 3 * H; }
  int brakingRow(int v) const noexcept { return terminalRow(v) + 1; }
};

/// Our footprint around the CoG, for the distance rows [m].
struct Footprint {
  double half_width = 0.0;
  double front = 0.0;  ///< front bumper ahead of the CoG (0 with centre-to-centre gaps)
  double rear = 0.0;   ///< rear bumper behind the CoG
};

/// The condensed prediction z~ = Gamma u~ + e (stacked z~_1..z~_H) and the error weights.
struct Condensed {
  Eigen::MatrixXd Gamma;      ///< 6H x 2H, block (k, j) = A_{k-1}..A_{j+1} B_j
  Eigen::VectorXd e;          ///< 6H, the free response from z~_0 with the affine residuals
  Eigen::VectorXd qbar;       ///< 6H, diag(Q, .., Q, Q_f)
  State zt0 = State::Zero();  ///< z~_0 = z_0 - z_ref,0 (heading wrapped)
  /// The terminal weight on z~_H when full_terminal (the Riccati terminal cost), else
  /// diag(qbar's last block).
  StateMatrix Pf = StateMatrix::Zero();
  bool full_terminal = false;
  void resize(const QpLayout& l, const MpcSettings& s);
};

/// A plan of an earlier step (the last optimal one): z_0..z_H, u_0..u_{H-1}, and its age in
/// control steps (0: computed at the previous step). The QP stages linearise along it, shifted
/// by one step, only when it is fresh (age 0); the fallback follows it, shifted by age + 1.
struct Plan {
  std::vector<State> z;
  std::vector<Input> u;
  bool available = false;  ///< a plan exists (since construction or the last reset)
  int age = 0;
  bool fresh() const noexcept { return available && age == 0; }
};

// 1. Linearise along the reference (eq. 3.3): lin[i] at (z_ref,i, u_ref,i), and the affine
// residual c_i = F(z_ref,i, u_ref,i) - z_ref,i+1 (heading wrapped; zero unless affine_residual).
void linearise(const PredictionModel& model, const MpcSettings& s, const MpcInput& in,
               std::vector<Linearisation>& lin, std::vector<State>& c) noexcept;

// 2a. Condense the prediction: Gamma and e from A_d, B_d, c and z~_0.
void condensePrediction(const std::vector<Linearisation>& lin, const std::vector<State>& c,
                        const MpcInput& in, Condensed& cd) noexcept;
// 2b. The cost: H_uu = 2 (Gamma' Qbar Gamma + Rbar + D' R_d D), f_u = 2 (Gamma' Qbar e + D' R_d d)
// into the input block of q.H and q.f (the slack entries are constant, set at construction).
void condenseCost(const MpcSettings& s, const MpcInput& in, const std::vector<Linearisation>& lin,
                  const Condensed& cd, qp::QpProblem& q) noexcept;

// 3. Constraints, one family each.
void inputBounds(const MpcSettings& s, const MpcInput& in, const QpLayout& l,
                 qp::QpProblem& q) noexcept;  // eq. 3.16
void inputRateRows(const MpcSettings& s, const MpcInput& in, const QpLayout& l,
                   qp::QpProblem& q) noexcept;  // eq. 3.19-3.21 (the bounds; C is constant)
void stateErrorRows(const MpcSettings& s, const MpcInput& in, const QpLayout& l,
                    const Condensed& cd, qp::QpProblem& q) noexcept;  // eq. 3.22-3.27
void lateralAccelRows(const PredictionModel& model, const MpcSettings& s, const MpcInput& in,
                      const QpLayout& l, const std::vector<Linearisation>& lin, const Condensed& cd,
                      const Plan& prev, qp::QpProblem& q) noexcept;
/// The nearest max_vehicles vehicles by distance to z_0, nearest first, into order; returns how
/// many.
int nearestVehicles(const MpcInput& in, int max_vehicles, std::span<int> order) noexcept;
/// Safe distance (eq. 3.28-3.33) and, with the safety layer, the collision rows and the braking
/// terminal set. Rows not imposed at this step are free and zero (written[r] tracks the rows
/// holding coefficients, relative to row_dist). Returns the number of vehicles constrained.
int distanceRows(const MpcSettings& s, const MpcInput& in, const QpLayout& l, const Condensed& cd,
                 const Plan& prev, const Footprint& own, std::span<std::uint8_t> written,
                 qp::QpProblem& q) noexcept;
/// The gap-keeping reference's buffers (H + 1 entries each), sized at construction.
struct GapReference {
  std::vector<State> z;
  std::vector<Input> u;
  std::vector<double> s_ref, s, v, cap, v_lead;
  void resize(int horizon);
};
/// The gap-keeping reference (MpcSettings::gap_reference): the given reference slowed along its
/// own path where a preceding vehicle in our lane (its nominal prediction) would come closer than
/// d_des(v). Writes g.z, g.u and returns true when it changed the reference; false (g untouched
/// but for its scratch) when no vehicle constrains it. Step 0 is never moved.
bool gapReference(const MpcSettings& s, const MpcInput& in, const Footprint& own,
                  GapReference& g) noexcept;
/// Safety layer: the soft comfort deceleration a_i >= accel_min - eps_dec (its coefficients are
/// constant, set at construction) and v_x,k >= -eps_safety wherever the horizon can reach
/// standstill. Without the layer the rows stay free.
void longitudinalRows(const MpcSettings& s, const MpcInput& in, const QpLayout& l,
                      const Condensed& cd, qp::QpProblem& q) noexcept;
/// The along-path motion of another vehicle braking at decel >= 0 from speed v until it stops:
/// distance covered after t, and its speed then (clamped at 0). A vehicle with v <= 0 (reversing)
/// moves at v: its braking is not counted on.
double brakingDistance(double v, double decel, double t) noexcept;
double brakingSpeed(double v, double decel, double t) noexcept;
/// The braking terminal set's bound on our stopping distance from the speed v_H at the end of
/// the horizon: d_stop(v) = tau v + v^2 / (2 a_s) <= beta v - gamma on [v_lo, v_ub], the speeds
/// the horizon can reach from v0 (chord of v^2).
struct BrakingChord {
  double v_lo = 0.0, v_ub = 0.0, tau = 0.0, decel = 0.0, beta = 0.0, gamma = 0.0;
};
BrakingChord brakingChord(const MpcSettings& s, double v0) noexcept;

// 4. Solve, warm-started (when warm is set) from the previous working set, as it is or shifted by
// one step (shift).
void shiftWorkingSet(const QpLayout& l, const qp::WorkingSet& prev, qp::WorkingSet& out) noexcept;
const qp::QpResult& solve(const QpLayout& l, qp::QpSolver& solver, const qp::QpProblem& q,
                          bool warm, bool shift, qp::WorkingSet& warm_set) noexcept;

// 5. Unpack a solution: u*, the predicted trajectory, slacks and the activity diagnostics.
void unpack(const QpLayout& l, const MpcInput& in, const Condensed& cd, const qp::QpResult& r,
            MpcResult& out) noexcept;

/// The deceleration [m/s^2, >= 0] that stops us behind every preceding vehicle in our lane,
/// were it to brake at a_w = max(lead_brake_decel_mps2, its measured braking) now: v^2 / (2 (gap -
/// collision_gap + v_P^2 / (2 a_w))) over the vehicles (0 without any).
double requiredDecel(const MpcSettings& s, const MpcInput& in, const Footprint& own) noexcept;

// The fallback (docs/controller.md): its input sequence from the last command `last_u` and the
// plan (followed from index age + 1), and its prediction by the model (NaN when !predict). It
// never accelerates, brakes at what the traffic requires (at least the comfort deceleration, at
// most the emergency one), and stops braking at standstill (no reversing).
void fallback(const PredictionModel& model, const MpcSettings& s, const MpcInput& in,
              const Footprint& own, const Input& last_u, const Plan& plan, bool predict,
              MpcResult& out) noexcept;

}  // namespace truckmpc::mpc::detail
