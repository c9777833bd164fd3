// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// The safety layer's rows (docs/controller.md, "Safety in traffic") against independent
// evaluations: the collision rows and the braking terminal row at a random QP point (inputs and
// slacks) against the gap of the linear prediction Gamma x + e to a lead moved by closed-form
// braking, with and without bumpers, in the straight frame and in path coordinates on a circular
// arc (arc length in closed form); the chord bound and the jerk-limited stopping distance it must
// bound; the QP layout; the v_x >= 0 rows; and the review's bug fixes (each test here failed
// before its fix).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "mpc/detail/mpc_stages.hpp"
#include "truckmpc/mpc/mpc_controller.hpp"
#include "truckmpc/vehicle/vehicle_file.hpp"

namespace truckmpc::mpc::detail {
namespace {

constexpr double kDt = 0.05;
constexpr double kInf = std::numeric_limits<double>::infinity();

// Closed forms, written here independently of mpc_stages.cpp.
double brakeDist(double v, double a, double t) {
  if (v <= 0.0 || a <= 0.0) return v * t;
  return t < v / a ? v * t - 0.5 * a * t * t : v * v / (2.0 * a);
}
double brakeSpeed(double v, double a, double t) {
  return v <= 0.0 ? v : std::max(v - a * t, 0.0);
}

// Our stopping distance from speed v and acceleration a0, ramping at the jerk limit J to -ab and
// holding it (continuous time, constant-jerk steps of h, the last partial step in closed form).
double jerkLimitedStop(double v, double a0, double ab, double jerk) {
  const double h = 1e-4;
  double x = 0.0, a = a0;
  while (v > 0.0) {
    const double a_next = std::max(a - jerk * h, -ab);
    const double j = (a_next - a) / h;  // constant jerk over the step
    const double v_next = v + a * h + 0.5 * j * h * h;
    if (v_next <= 0.0) {
      x += v * v / (2.0 * std::max(-a, 1e-12));  // v falls only while a < 0
      break;
    }
    x += v * h + 0.5 * a * h * h + j * h * h * h / 6.0;
    v = v_next;
    a = a_next;
  }
  return x;
}

// Stage data at horizon H on a given reference, with an empty plan (the overlap test then uses
// the reference poses).
struct Rows {
  vehicle::VehicleParams params = vehicle::loadDefaultTruck();
  MpcSettings s;
  std::shared_ptr<BicyclePrediction> model;
  QpLayout l;
  std::vector<Linearisation> lin;
  std::vector<State> c;
  Condensed cd;
  qp::QpProblem q;
  Plan plan;
  MpcInput in;
  std::vector<State> zr;
  std::vector<Input> ur;
  std::vector<std::uint8_t> written;
  Rows(std::vector<State> z_ref, const State& z0) : zr(std::move(z_ref)) {
    s.horizon = static_cast<int>(zr.size()) - 1;
    s.prediction_substeps = 4;
    const int H = s.horizon;
    model = std::make_shared<BicyclePrediction>(params, s.model, s.prediction_substeps);
    ur.assign(H + 1, Input::Zero());
    l = QpLayout::make(H, s.max_vehicles);
    lin.assign(H, Linearisation{});
    c.assign(H, State::Zero());
    cd.resize(l, s);
    q.H.setZero(l.n, l.n);
    q.f.setZero(l.n);
    q.C.setZero(l.m, l.n);
    q.l_c.setConstant(l.m, -kInf);
    q.u_c.setConstant(l.m, kInf);
    q.l.setConstant(l.n, -kInf);
    q.u.setConstant(l.n, kInf);
    plan.z.assign(H + 1, State::Zero());
    plan.u.assign(H, Input::Zero());
    written.assign(l.m - l.row_dist, 0);
    in.z0 = z0;
    in.z_ref = zr;
    in.u_ref = ur;
    in.u_prev = Input::Zero();
    linearise(*model, s, in, lin, c);
    condensePrediction(lin, c, in, cd);
  }
  // A random QP point: inputs of a few tenths, every slack positive.
  Eigen::VectorXd randomPoint(unsigned seed) const {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-0.4, 0.4), p(0.05, 0.5);
    Eigen::VectorXd x(l.n);
    for (int i = 0; i < l.nu; ++i) x(i) = u(rng);
    for (int i = l.nu; i < l.n; ++i) x(i) = p(rng);
    return x;
  }
  // Our predicted state z_k = z_ref,k + (Gamma x + e)_k.
  State predicted(const Eigen::VectorXd& x, int k) const {
    const Eigen::VectorXd zt = cd.Gamma * x.head(l.nu) + cd.e;
    return zr[k] + State(zt.segment<kNumStates>(kNumStates * (k - 1)));
  }
  // The chord-bounded stopping distance, from the settings alone.
  double chordStop(double v_h) const {
    const double th = s.horizon * s.dt_s,
                 ab = std::min(s.emergency_decel_mps2, s.lead_brake_decel_mps2);
    const double v_lo = std::max(0.0, in.z0[kVx] - (s.emergency_decel_mps2 + 0.5) * th);
    const double v_ub = std::max(in.z0[kVx], 0.0) + s.accel_max_mps2 * th + 0.5;
    const double tau = std::pow(s.accel_max_mps2 + ab, 2) / (2.0 * s.jerk_max_mps3 * ab);
    return tau * v_h + ((v_lo + v_ub) * v_h - v_lo * v_ub) / (2.0 * ab);
  }
};

// A straight road at heading phi through the origin, at speed v: z_ref,k at s = v k T_s.
std::vector<State> straightRoad(int H, double phi, double v) {
  std::vector<State> z(H + 1);
  for (int k = 0; k <= H; ++k) {
    const double s = v * kDt * k;
    z[k] << s * std::cos(phi), s * std::sin(phi), phi, v, 0, 0;
  }
  return z;
}

// A circular arc of radius R turning left from the origin (heading 0), at speed v: z_ref,k at
// the angle theta_k = v k T_s / R; its arc length to k is v k T_s.
std::vector<State> circularArc(int H, double radius, double v) {
  std::vector<State> z(H + 1);
  for (int k = 0; k <= H; ++k) {
    const double th = v * kDt * k / radius;
    z[k] << radius * std::sin(th), radius * (1.0 - std::cos(th)), th, v, 0, v / radius;
  }
  return z;
}

struct LeadCase {
  double ahead, speed, accel, length;
  Footprint own;
};

// The collision rows (k = 2..H) and the braking terminal row at a random point x: row value
// minus bound = the worst-case gap (lead braking at max(a_P, its measured braking) from now,
// closed form) of the linear prediction, minus the collision gap, plus eps_safety; and, at H,
// minus the chord-bounded stopping distance plus the lead's own stopping distance. Straight road
// at 0.3 rad (the frame rotation is exercised), leads with and without length, one that stops
// within the horizon, one that brakes harder than a_P.
TEST(MpcSafetyRows, CollisionAndBrakingRowsAreTheWorstCaseGap) {
  const double phi = 0.3;
  const int H = 18;
  State z0 = straightRoad(H, phi, 12.0)[0];
  z0[kX] += 0.2;
  z0[kY] -= 0.1;
  z0[kVx] = 11.0;
  z0[kVy] = 0.05;
  const Footprint point{1.275, 0.0, 0.0}, bumpers{1.275, 5.2, 11.3};
  for (const LeadCase& lc :
       {LeadCase{40.0, 8.0, 0.0, 0.0, point}, LeadCase{40.0, 8.0, 0.0, 8.0, bumpers},
        LeadCase{30.0, 3.0, 0.0, 4.5, bumpers}, LeadCase{35.0, 9.0, -6.0, 0.0, point},
        LeadCase{35.0, 9.0, -2.0, 12.0, bumpers}}) {
    Rows f(straightRoad(H, phi, 12.0), z0);
    OtherVehicle lead;
    lead.x_m = lc.ahead * std::cos(phi);
    lead.y_m = lc.ahead * std::sin(phi);
    lead.heading_rad = phi;
    lead.speed_mps = lc.speed;
    lead.accel_mps2 = lc.accel;
    lead.length_m = lc.length;
    f.in.vehicles = std::span<const OtherVehicle>(&lead, 1);
    ASSERT_EQ(distanceRows(f.s, f.in, f.l, f.cd, f.plan, lc.own, f.written, f.q), 1);
    const Eigen::VectorXd x = f.randomPoint(11);
    const Eigen::VectorXd val = f.q.C * x;
    const double a_w = std::max(f.s.lead_brake_decel_mps2, -lc.accel);
    const double eps = x(f.l.slackSafety());
    for (int k = 2; k <= H; ++k) {
      const State z = f.predicted(x, k);
      const double t = k * kDt;
      const double px = lead.x_m + brakeDist(lc.speed, a_w, t) * std::cos(phi);
      const double py = lead.y_m + brakeDist(lc.speed, a_w, t) * std::sin(phi);
      const double gap = std::cos(phi) * (px - z[kX]) + std::sin(phi) * (py - z[kY]) -
                         lc.own.front - 0.5 * lc.length;
      const int r = f.l.distanceRow(0, k) + 2;
      EXPECT_NEAR(val(r) - f.q.l_c(r), gap - f.s.collision_gap_m + eps, 1e-9)
          << "k " << k << " ahead " << lc.ahead << " length " << lc.length;
      EXPECT_EQ(f.q.C(r, f.l.slackSafety()), 1.0);
      if (k < H) continue;
      const double vp = brakeSpeed(lc.speed, a_w, t);
      const int rb = f.l.brakingRow(0);
      EXPECT_NEAR(val(rb) - f.q.l_c(rb),
                  gap - f.chordStop(z[kVx]) - f.s.collision_gap_m + vp * vp / (2.0 * a_w) + eps,
                  1e-9)
          << "ahead " << lc.ahead << " length " << lc.length;
    }
  }
}

// In path coordinates on a circular arc (R = 60 m): the lead is given by its arc length ahead of
// z_ref,0 and its offset; the gap at k is s_P(t_k) - v k T_s (the reference's arc length, closed
// form) - our along-track error - the bumpers. The d_min, headway, collision, terminal and
// braking rows, nominal (constant speed) and worst case (braking at a_P).
TEST(MpcSafetyRows, PathCoordinateRowsOnACircularArc) {
  const int H = 18;
  const double R = 60.0, v = 10.0;
  for (const double len : {0.0, 8.0}) {
    State z0 = circularArc(H, R, v)[0];
    z0[kX] += 0.3;
    z0[kY] += 0.08;
    z0[kVx] = 10.5;
    Rows f(circularArc(H, R, v), z0);
    const Footprint own = len > 0.0 ? Footprint{1.275, 5.2, 11.3} : Footprint{1.275, 0.0, 0.0};
    OtherVehicle lead;
    const double s_p = 38.0;
    lead.has_path_coordinates = true;
    lead.path_s_m = s_p;
    lead.path_d_m = 0.2;
    lead.x_m = R * std::sin(s_p / R);
    lead.y_m = R * (1.0 - std::cos(s_p / R));
    lead.heading_rad = s_p / R;
    lead.speed_mps = 7.0;
    lead.length_m = len;
    f.in.vehicles = std::span<const OtherVehicle>(&lead, 1);
    ASSERT_EQ(distanceRows(f.s, f.in, f.l, f.cd, f.plan, own, f.written, f.q), 1);
    const Eigen::VectorXd x = f.randomPoint(5);
    const Eigen::VectorXd val = f.q.C * x;
    const double eps = x(f.l.slackSafety()), eps_d = x(f.l.slackDistance(0));
    const double ap = f.s.lead_brake_decel_mps2, m = f.s.distance_margin_m;
    for (int k = 2; k <= H; ++k) {
      const State z = f.predicted(x, k);
      const double t = k * kDt, th = v * t / R;
      const double along_err =
          std::cos(th) * (z[kX] - f.zr[k][kX]) + std::sin(th) * (z[kY] - f.zr[k][kY]);
      const double base = -v * t - along_err - own.front - 0.5 * len;
      const double gap_nom = s_p + lead.speed_mps * t + base;
      const double gap_worst = s_p + brakeDist(lead.speed_mps, ap, t) + base;
      const int r = f.l.distanceRow(0, k);
      EXPECT_NEAR(val(r) - f.q.l_c(r), gap_nom - f.s.min_distance_m - m + eps_d, 1e-9) << k;
      EXPECT_NEAR(val(r + 1) - f.q.l_c(r + 1),
                  gap_nom - f.s.headway_s * z[kVx] - f.s.standstill_distance_m - m + eps_d, 1e-9)
          << k;
      EXPECT_NEAR(val(r + 2) - f.q.l_c(r + 2), gap_worst - f.s.collision_gap_m + eps, 1e-9) << k;
      if (k < H) continue;
      const int rt = f.l.terminalRow(0), rb = f.l.brakingRow(0);
      EXPECT_NEAR(val(rt) - f.q.l_c(rt),
                  gap_nom - f.s.terminal_closing_time_s * (z[kVx] - lead.speed_mps) -
                      f.s.min_distance_m - m + eps_d,
                  1e-9);
      const double vp = brakeSpeed(lead.speed_mps, ap, t);
      EXPECT_NEAR(
          val(rb) - f.q.l_c(rb),
          gap_worst - f.chordStop(z[kVx]) - f.s.collision_gap_m + vp * vp / (2.0 * ap) + eps, 1e-9);
    }
  }
}

// The chord: (v_lo + v_ub) v - v_lo v_ub >= v^2 on [v_lo, v_ub], equal at both ends; the
// interval is the one documented; beta v - gamma = tau v + chord / (2 a_s).
TEST(MpcSafetyRows, ChordBoundsTheSquareOnTheReachableSpeeds) {
  MpcSettings s;
  const double th = s.horizon * s.dt_s, ab = s.emergency_decel_mps2;
  for (const double v0 : {-0.2, 0.0, 0.3, 2.0, 4.0, 5.0, 10.0, 25.0}) {
    const BrakingChord c = brakingChord(s, v0);
    EXPECT_DOUBLE_EQ(c.v_lo, std::max(0.0, v0 - (ab + 0.5) * th)) << v0;
    EXPECT_DOUBLE_EQ(c.v_ub, std::max(v0, 0.0) + s.accel_max_mps2 * th + 0.5) << v0;
    ASSERT_LT(c.v_lo, c.v_ub);
    auto chord = [&](double v) { return (c.v_lo + c.v_ub) * v - c.v_lo * c.v_ub; };
    EXPECT_NEAR(chord(c.v_lo), c.v_lo * c.v_lo, 1e-9 * (1.0 + c.v_ub * c.v_ub));
    EXPECT_NEAR(chord(c.v_ub), c.v_ub * c.v_ub, 1e-9 * (1.0 + c.v_ub * c.v_ub));
    for (int i = 0; i <= 200; ++i) {
      const double v = c.v_lo + (c.v_ub - c.v_lo) * i / 200.0;
      EXPECT_GE(chord(v), v * v - 1e-12 * (1.0 + v * v)) << v0 << " " << v;
      EXPECT_NEAR(c.beta * v - c.gamma, c.tau * v + chord(v) / (2.0 * c.decel),
                  1e-12 * (1.0 + v * v));
    }
  }
}

// Bug (review 10): tau = (a_max + a_b) / (2 J) is half the ramp, the stopping distance's delay
// from zero acceleration only; from a_max the truck goes on accelerating during the ramp and the
// delay is (a_max + a_b)^2 / (2 J a_b) (0.156 s, not 0.125 s: 0.36 m at 11.4 m/s). The bound
// beta v - gamma must cover the jerk-limited stop from every speed of [v_lo, v_ub] and every
// acceleration in [-a_b, a_max], so that the braking set is conservative as documented.
TEST(MpcSafetyRows, ChordBoundsTheJerkLimitedStoppingDistance) {
  MpcSettings s;
  for (const double ab : {4.0, 6.0}) {
    s.emergency_decel_mps2 = ab;  // a_b = 6 > a_P = 4: the truck's stopping decel is a_P's
    for (const double v0 : {0.0, 2.0, 10.0, 25.0}) {
      const BrakingChord c = brakingChord(s, v0);
      const double a_s = std::min(ab, s.lead_brake_decel_mps2);
      for (int i = 0; i <= 4; ++i) {
        const double v = c.v_lo + (c.v_ub - c.v_lo) * i / 4.0;
        for (const double a0 : {-a_s, -1.0, 0.0, 0.5, s.accel_max_mps2}) {
          const double exact = jerkLimitedStop(v, a0, a_s, s.jerk_max_mps3);
          EXPECT_LE(exact, c.beta * v - c.gamma + 1e-6)
              << "a_b " << ab << " v0 " << v0 << " v " << v << " a0 " << a0;
        }
      }
    }
  }
}

// Every row of every block lies in [0, m) and belongs to exactly one block (together they are
// all m rows); the slack columns are distinct, within [nu, n) and are all n - nu of them; the
// shifted working set writes every row and bound.
TEST(MpcSafetyRows, LayoutBlocksAreDisjointAndInside) {
  for (const auto& [H, nv] :
       std::vector<std::pair<int, int>>{{1, 0}, {1, 1}, {4, 2}, {18, 2}, {7, 16}}) {
    const QpLayout l = QpLayout::make(H, nv);
    std::vector<int> hits(l.m, 0);
    int out_of_range = 0;
    auto hit = [&](int r) {
      if (r < 0 || r >= l.m) {
        ++out_of_range;
        return;
      }
      ++hits[r];
    };
    for (int i = 0; i < H; ++i)
      for (int j = 0; j < kNumInputs; ++j) hit(l.row_rate + kNumInputs * i + j);
    for (int k = 1; k <= H; ++k)
      for (int c = 0; c < kNumStates; ++c)
        for (int j = 0; j < 2; ++j) hit(l.row_state + 2 * (kNumStates * (k - 1) + c) + j);
    for (int i = 0; i < H; ++i)
      for (int j = 0; j < 2; ++j) hit(l.row_ay + 2 * i + j);
    for (int i = 0; i < H; ++i)
      for (int j = 0; j < 2; ++j) hit(l.row_long + 2 * i + j);
    for (int v = 0; v < nv; ++v) {
      for (int k = 1; k <= H; ++k)
        for (int j = 0; j < 3; ++j) hit(l.distanceRow(v, k) + j);
      hit(l.terminalRow(v));
      hit(l.brakingRow(v));
    }
    EXPECT_EQ(out_of_range, 0) << H << " " << nv;
    for (int r = 0; r < l.m; ++r)
      EXPECT_EQ(hits[r], 1) << "row " << r << " H " << H << " nv " << nv;
    std::vector<int> cols;
    for (int c = 0; c < kNumSlacks; ++c) cols.push_back(l.nu + c);
    cols.push_back(l.slackDecel());
    cols.push_back(l.slackSafety());
    for (int v = 0; v < nv; ++v) cols.push_back(l.slackDistance(v));
    std::vector<int> sorted = cols;
    std::sort(sorted.begin(), sorted.end());
    EXPECT_EQ(std::adjacent_find(sorted.begin(), sorted.end()), sorted.end());
    for (int c : cols) {
      EXPECT_GE(c, l.nu);
      EXPECT_LT(c, l.n);
    }
    EXPECT_EQ(static_cast<int>(cols.size()), l.n - l.nu);
    qp::WorkingSet prev(l.n, l.m), out(l.n, l.m);
    std::fill(prev.rows.begin(), prev.rows.end(), qp::ActiveSide::kLower);
    std::fill(prev.bounds.begin(), prev.bounds.end(), qp::ActiveSide::kUpper);
    shiftWorkingSet(l, prev, out);
    for (int r = 0; r < l.m; ++r) EXPECT_EQ(out.rows[r], qp::ActiveSide::kLower) << r;
    for (int b = 0; b < l.n; ++b) EXPECT_EQ(out.bounds[b], qp::ActiveSide::kUpper) << b;
  }
}

// The shift of the safety layer's blocks: the comfort and v_x rows, the collision rows (third
// row of each step) move by one step; the braking row keeps its own.
TEST(MpcSafetyRows, ShiftWorkingSetMovesTheSafetyBlocks) {
  const QpLayout l = QpLayout::make(5, 2);
  qp::WorkingSet prev(l.n, l.m), out(l.n, l.m);
  for (int i = 0; i < l.m; ++i) prev.rows[i] = static_cast<qp::ActiveSide>(i % 3);
  shiftWorkingSet(l, prev, out);
  for (int k = 0; k < 5; ++k) {
    const int from = std::min(k + 1, 4);
    for (int j = 0; j < 2; ++j)
      EXPECT_EQ(out.rows[l.row_long + 2 * k + j], prev.rows[l.row_long + 2 * from + j]);
    for (int v = 0; v < 2; ++v)
      EXPECT_EQ(out.rows[l.distanceRow(v, k + 1) + 2], prev.rows[l.distanceRow(v, from + 1) + 2]);
  }
  for (int v = 0; v < 2; ++v) EXPECT_EQ(out.rows[l.brakingRow(v)], prev.rows[l.brakingRow(v)]);
}

// The v_x >= 0 rows: imposed at step k exactly when the horizon can reach standstill by k (v_0 -
// (a_b + 0.5) k T_s < 0.5), as v_k + eps_safety >= 0 of the linear prediction; otherwise free
// and zero (also after having been imposed). Where a row is free, no admissible braking (a >=
// -a_b throughout) drives the linear prediction's v_k to zero. Without the layer: no rows.
TEST(MpcSafetyRows, SpeedRowsImposedExactlyWhenStandstillIsReachable) {
  const int H = 18;
  const double v_ref = 8.0;
  for (const bool layer : {true, false}) {
    State z0 = straightRoad(H, 0.0, v_ref)[0];
    Rows f(straightRoad(H, 0.0, v_ref), z0);
    f.s.emergency_braking = layer;
    const double ab = f.s.emergency_decel_mps2;
    for (const double v0 : {0.0, 0.4, 1.5, 3.0, 4.0, 6.0, 12.0, 2.0, 20.0, 0.0, 20.0}) {
      f.in.z0[kVx] = v0;
      condensePrediction(f.lin, f.c, f.in, f.cd);
      longitudinalRows(f.s, f.in, f.l, f.cd, f.q);
      Eigen::VectorXd brake = Eigen::VectorXd::Zero(f.l.nu);
      for (int i = 0; i < H; ++i) brake(kNumInputs * i + kAccel) = -ab - f.ur[i][kAccel];
      for (int k = 1; k <= H; ++k) {
        const int r = f.l.row_long + 2 * (k - 1) + 1, gr = kNumStates * (k - 1) + kVx;
        const bool reach = layer && v0 - (ab + 0.5) * k * kDt < 0.5;
        if (!reach) {
          EXPECT_EQ(f.q.l_c(r), -kInf) << v0 << " " << k;
          EXPECT_EQ(f.q.C.row(r).cwiseAbs().maxCoeff(), 0.0) << v0 << " " << k;
          if (layer) {
            const double v_min = f.zr[k][kVx] + f.cd.e(gr) + f.cd.Gamma.row(gr).dot(brake);
            EXPECT_GT(v_min, 0.0) << v0 << " " << k;
          }
          continue;
        }
        EXPECT_NEAR(f.q.l_c(r), -f.zr[k][kVx] - f.cd.e(gr), 1e-12) << v0 << " " << k;
        EXPECT_EQ(f.q.C.row(r).head(kNumInputs * k), f.cd.Gamma.row(gr).head(kNumInputs * k));
        EXPECT_EQ(f.q.C(r, f.l.slackSafety()), 1.0);
        EXPECT_EQ(f.q.C.row(r).segment(kNumInputs * k, f.l.n - kNumInputs * k).cwiseAbs().sum(),
                  1.0);
      }
    }
  }
}

// Bug (review 10): brakingDistance of a vehicle with a negative speed (reversing, towards us)
// was positive (0.5 v t_stop with t_stop < 0): it was predicted to move away.
TEST(MpcSafetyRows, BrakingDistanceOfAReversingVehicle) {
  EXPECT_DOUBLE_EQ(brakingDistance(-2.0, 4.0, 1.0), -2.0);
  EXPECT_LE(brakingDistance(-0.5, 4.0, 0.9), 0.0);
  EXPECT_DOUBLE_EQ(brakingSpeed(-2.0, 4.0, 1.0), 0.0);  // along-track speed clamped as before
}

// Bug (review 10): with a prediction given (predicted_xy, predicted_path_s) the "worst case" was
// the prediction itself, not braking at a_P from now: a lead predicted at constant speed that
// brakes at a_P was not covered. The worst case is the nearer of the two.
TEST(MpcSafetyRows, WorstCaseWithAPredictionIsTheNearerOfItAndBraking) {
  const int H = 18;
  State z0 = straightRoad(H, 0.0, 10.0)[0];
  Rows f(straightRoad(H, 0.0, 10.0), z0);
  const Footprint own{1.275, 0.0, 0.0};
  OtherVehicle lead;
  lead.x_m = 30.0;
  lead.speed_mps = 9.0;
  std::vector<Eigen::Vector2d> pred(H + 1);
  std::vector<double> pred_s(H + 1);
  for (int k = 0; k <= H; ++k) {
    pred[k] = Eigen::Vector2d(30.0 + 9.0 * k * kDt, 0.0);
    pred_s[k] = 30.0 + 9.0 * k * kDt;
  }
  const Eigen::VectorXd x = f.randomPoint(3);
  const double ap = f.s.lead_brake_decel_mps2;
  for (const bool path : {false, true}) {
    OtherVehicle o = lead;
    if (path) {
      o.has_path_coordinates = true;
      o.path_s_m = 30.0;
      o.predicted_path_s = pred_s;
    } else {
      o.predicted_xy = pred;
    }
    f.in.vehicles = std::span<const OtherVehicle>(&o, 1);
    ASSERT_EQ(distanceRows(f.s, f.in, f.l, f.cd, f.plan, own, f.written, f.q), 1);
    const Eigen::VectorXd val = f.q.C * x;
    for (int k = 2; k <= H; ++k) {
      const State z = f.predicted(x, k);
      const double t = k * kDt;
      const double gap = 30.0 + brakeDist(9.0, ap, t) - z[kX];
      const int r = f.l.distanceRow(0, k) + 2;
      EXPECT_NEAR(val(r) - f.q.l_c(r), gap - f.s.collision_gap_m + x(f.l.slackSafety()), 1e-9)
          << "path " << path << " k " << k;
      const double gap_nom = 30.0 + 9.0 * t - z[kX];  // the nominal rows follow the prediction
      EXPECT_NEAR(val(r - 2) - f.q.l_c(r - 2),
                  gap_nom - f.s.min_distance_m - f.s.distance_margin_m + x(f.l.slackDistance(0)),
                  1e-9);
      if (k < H) continue;
      const double vp = brakeSpeed(9.0, ap, t);
      const int rb = f.l.brakingRow(0);
      EXPECT_NEAR(val(rb) - f.q.l_c(rb),
                  gap - f.chordStop(z[kVx]) - f.s.collision_gap_m + vp * vp / (2.0 * ap) +
                      x(f.l.slackSafety()),
                  1e-9)
          << "path " << path;
    }
  }
}

// Bug (review 10): requiredDecel used a_P for the lead's stopping distance even when the lead was
// measured braking harder, and in path coordinates tested lane overlap with the lead's offset
// from the path alone, not relative to ours.
TEST(MpcSafetyRows, RequiredDecelUsesTheMeasuredBrakingAndOurOffset) {
  MpcSettings s;
  const Footprint own{1.275, 0.0, 0.0};
  const std::vector<State> zr = straightRoad(s.horizon, 0.0, 10.0);
  const std::vector<Input> ur(s.horizon + 1, Input::Zero());
  MpcInput in;
  in.z0 = zr[0];
  in.z0[kVx] = 15.0;
  in.z_ref = zr;
  in.u_ref = ur;
  OtherVehicle lead;
  lead.x_m = 30.0;
  lead.speed_mps = 6.0;
  lead.accel_mps2 = -6.0;
  in.vehicles = std::span<const OtherVehicle>(&lead, 1);
  const double room = 30.0 - s.collision_gap_m + 36.0 / (2.0 * 6.0);
  EXPECT_NEAR(requiredDecel(s, in, own), 225.0 / (2.0 * room), 1e-12);
  // Path coordinates: 2.0 m right of the path, we are 1.5 m left of it: 3.5 m apart, more than
  // the overlap width 0.5 W_P + W/2 + y_safe = 3.05 m: not in our lane.
  lead.accel_mps2 = 0.0;
  lead.has_path_coordinates = true;
  lead.path_s_m = 30.0;
  lead.path_d_m = -2.0;
  in.z0[kY] = 1.5;
  EXPECT_EQ(requiredDecel(s, in, own), 0.0);
  in.z0[kY] = -1.5;  // now 0.5 m apart: in our lane
  EXPECT_GT(requiredDecel(s, in, own), 0.0);
}

}  // namespace
}  // namespace truckmpc::mpc::detail

namespace truckmpc::mpc {
namespace {

constexpr double kDt = 0.05;
constexpr double kInf = std::numeric_limits<double>::infinity();

// Bug (review 10): inputIsValid checked the sizes of predicted_xy / predicted_path_s but not
// their values, and not the signs of width and length: a NaN prediction reached the QP's rows,
// a negative length moved the lead's rear bumper ahead of it.
TEST(MpcSafetyRows, InvalidVehicleFieldsAreInvalidInput) {
  const auto params = vehicle::loadDefaultTruck();
  MpcSettings s;
  MpcController mpc(params, s);
  std::vector<State> zr(s.horizon + 1);
  for (int k = 0; k <= s.horizon; ++k) zr[k] << 10.0 * kDt * k, 0, 0, 10, 0, 0;
  const std::vector<Input> ur(s.horizon + 1, Input::Zero());
  MpcInput in;
  in.z0 = zr[0];
  in.z_ref = zr;
  in.u_ref = ur;
  std::vector<Eigen::Vector2d> pred(s.horizon + 1, Eigen::Vector2d(30.0, 0.0));
  std::vector<double> pred_s(s.horizon + 1, 30.0);
  OtherVehicle lead;
  lead.x_m = 30.0;
  lead.speed_mps = 10.0;
  in.vehicles = std::span<const OtherVehicle>(&lead, 1);
  ASSERT_EQ(mpc.step(in).status, MpcStatus::kOptimal);
  pred[7].x() = std::numeric_limits<double>::quiet_NaN();
  lead.predicted_xy = pred;
  EXPECT_EQ(mpc.step(in).status, MpcStatus::kInvalidInput);
  lead.predicted_xy = {};
  lead.has_path_coordinates = true;
  lead.path_s_m = 30.0;
  pred_s[4] = std::numeric_limits<double>::infinity();
  lead.predicted_path_s = pred_s;
  EXPECT_EQ(mpc.step(in).status, MpcStatus::kInvalidInput);
  lead.predicted_path_s = {};
  lead.has_path_coordinates = false;
  lead.length_m = -5.0;
  EXPECT_EQ(mpc.step(in).status, MpcStatus::kInvalidInput);
  lead.length_m = 5.0;
  lead.width_m = -1.0;
  EXPECT_EQ(mpc.step(in).status, MpcStatus::kInvalidInput);
  lead.width_m = 2.55;
  EXPECT_EQ(mpc.step(in).status, MpcStatus::kOptimal);
}

// The constant structure set in the constructor: every slack column bounded below by 0 with
// the common quadratic weight and its own linear weight (rho_lin for the state and a_y slacks,
// then comfort, safety, safe distance per vehicle); the comfort rows a~_i + eps_dec >= a_min -
// a_ref,i, and the input bound at -a_b. Without the layer the comfort rows are free and zero.
TEST(MpcSafetyRows, ControllerSlackColumnsAndComfortRows) {
  const auto params = vehicle::loadDefaultTruck();
  for (const bool layer : {true, false}) {
    MpcSettings s;
    s.emergency_braking = layer;
    s.max_vehicles = 3;
    MpcController mpc(params, s);
    const detail::QpLayout l = detail::QpLayout::make(s.horizon, s.max_vehicles);
    ASSERT_EQ(mpc.numQpVariables(), l.n);
    ASSERT_EQ(mpc.numQpRows(), l.m);
    std::vector<State> zr(s.horizon + 1);
    std::vector<Input> ur(s.horizon + 1, Input::Zero());
    for (int k = 0; k <= s.horizon; ++k) {
      zr[k] << 10.0 * kDt * k, 0, 0, 10, 0, 0;
      ur[k][kAccel] = -0.3 + 0.05 * k;
    }
    MpcInput in;
    in.z0 = zr[0];
    in.z_ref = zr;
    in.u_ref = ur;
    ASSERT_EQ(mpc.step(in).status, MpcStatus::kOptimal);
    const qp::QpProblem& q = mpc.lastQp();
    for (int c = l.nu; c < l.n; ++c) {
      EXPECT_EQ(q.l(c), 0.0) << c;
      EXPECT_EQ(q.u(c), kInf) << c;
      EXPECT_EQ(q.H(c, c), 2.0 * s.slack_weight_quadratic) << c;
      const double w = c < l.nu + detail::kNumSlacks ? s.slack_weight_linear
                       : c == l.slackDecel()         ? s.comfort_decel_weight
                       : c == l.slackSafety()        ? s.safety_weight
                                                     : s.safe_distance_weight;
      EXPECT_EQ(q.f(c), w) << c;
    }
    for (int v = 0; v < s.max_vehicles; ++v)
      EXPECT_EQ(q.f(l.slackDistance(v)), s.safe_distance_weight);
    for (int i = 0; i < s.horizon; ++i) {
      const int r = l.row_long + 2 * i;
      const int a = kNumInputs * i + kAccel;
      EXPECT_EQ(q.l(a), (layer ? -s.emergency_decel_mps2 : s.accel_min_mps2) - ur[i][kAccel]);
      if (!layer) {
        EXPECT_EQ(q.l_c(r), -kInf);
        EXPECT_EQ(q.C.row(r).cwiseAbs().maxCoeff(), 0.0);
        continue;
      }
      EXPECT_EQ(q.l_c(r), s.accel_min_mps2 - ur[i][kAccel]) << i;
      EXPECT_EQ(q.u_c(r), kInf);
      EXPECT_EQ(q.C(r, a), 1.0);
      EXPECT_EQ(q.C(r, l.slackDecel()), 1.0);
      EXPECT_EQ(q.C.row(r).cwiseAbs().sum(), 2.0) << i;
    }
  }
}

// Bug (review 10): without the safety layer the result reported safety_slack = 0 and
// safe_distance_slack = 0 where the header documents NaN (the layer's slacks do not exist).
TEST(MpcSafetyRows, NoSafetySlacksWithoutTheLayer) {
  const auto params = vehicle::loadDefaultTruck();
  MpcSettings s;
  s.emergency_braking = false;
  MpcController mpc(params, s);
  std::vector<State> zr(s.horizon + 1);
  for (int k = 0; k <= s.horizon; ++k) zr[k] << 10.0 * kDt * k, 0, 0, 10, 0, 0;
  const std::vector<Input> ur(s.horizon + 1, Input::Zero());
  MpcInput in;
  in.z0 = zr[0];
  in.z_ref = zr;
  in.u_ref = ur;
  const auto& r = mpc.step(in);
  ASSERT_EQ(r.status, MpcStatus::kOptimal);
  EXPECT_TRUE(std::isnan(r.safety_slack));
  EXPECT_TRUE(std::isnan(r.safe_distance_slack));
}

}  // namespace
}  // namespace truckmpc::mpc
