// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#include "truckmpc/mpc/mpc_controller.hpp"

#include "truckmpc/common/validation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "mpc/detail/mpc_stages.hpp"
#include "mpc/detail/terminal_cost.hpp"

namespace truckmpc::mpc {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
using detail::kNumSlacks;

using Clock = std::chrono::steady_clock;
double microseconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::micro>(b - a).count();
}

constexpr const char* kOwner = "mpc setting";

void range(const std::string& prefix, const char* field, double v, double lo, double hi,
           bool lo_open = false) {
  requireRange(kOwner, prefix + field, v, lo, hi, lo_open);
}

// Every entry of a diagonal weight or bound in [lo, hi] ((lo, hi] with lo_open); the message
// names the first entry that is not.
template <typename V>
void rangeEach(const std::string& prefix, const char* field, const V& v, double lo, double hi,
               bool lo_open = false) {
  for (int i = 0; i < v.size(); ++i) {
    requireRange(kOwner, prefix + field + "[" + std::to_string(i) + "]", v(i), lo, hi, lo_open);
  }
}

}  // namespace

bool qpResultUsable(const qp::QpResult& r, const qp::QpSettings& settings) noexcept {
  const bool accurate_enough =
      r.status == qp::QpStatus::kSolved || (r.status == qp::QpStatus::kSolvedInaccurate &&
                                            r.primal_residual <= settings.primal_tolerance);
  return accurate_enough && r.x.allFinite();
}

const char* toString(MpcStatus s) noexcept {
  switch (s) {
    case MpcStatus::kNotRun:
      return "not_run";
    case MpcStatus::kOptimal:
      return "optimal";
    case MpcStatus::kFallback:
      return "fallback";
    case MpcStatus::kInvalidInput:
      return "invalid_input";
  }
  return "unknown";
}

// The one definition of the controller settings' ranges; the scenario loader reads without
// ranges and calls this (the allowed values of the two used to disagree).
void MpcSettings::validate(const std::string& p) const {
  range(p, "horizon", horizon, 1, 200);
  range(p, "dt_s", dt_s, 1e-3, 1.0);
  rangeEach(p, "q_diag", q_diag, 0.0, 1e9);
  rangeEach(p, "qf_diag", qf_diag, 0.0, 1e9);
  if (riccati_terminal_cost) {
    requireSetting(q_diag[kX] == q_diag[kY], kOwner, p + "q_diag[1]", q_diag[kY],
                   "equal to q_diag[0] with riccati_terminal_cost (a direction-free position "
                   "weight)");
  }
  rangeEach(p, "r_diag", r_diag, 0.0, 1e9, true);  // R positive definite
  rangeEach(p, "rate_weight_diag", rate_weight_diag, 0.0, 1e9);
  range(p, "accel_min_mps2", accel_min_mps2, -20.0, 0.0);
  range(p, "accel_max_mps2", accel_max_mps2, 0.0, 20.0);
  requireSetting(accel_min_mps2 < accel_max_mps2, kOwner, p + "accel_max_mps2", accel_max_mps2,
                 "> accel_min_mps2");
  range(p, "steer_max_rad", steer_max_rad, 0.0, 1.2, true);
  range(p, "jerk_max_mps3", jerk_max_mps3, 0.0, 1e3, true);
  range(p, "steer_rate_max_rad_s", steer_rate_max_rad_s, 0.0, 100.0, true);
  requireSetting(lateral_accel_transient_from_mps >= 0.0 &&
                     lateral_accel_transient_from_mps <= lateral_accel_transient_full_mps,
                 kOwner, p + "lateral_accel_transient_from_mps", lateral_accel_transient_from_mps,
                 "[0, lateral_accel_transient_full_mps]");
  requireSetting(lateral_accel_transient_full_mps > 0.0, kOwner,
                 p + "lateral_accel_transient_full_mps", lateral_accel_transient_full_mps,
                 "> 0 (+inf: never)");
  rangeEach(p, "state_error_max", state_error_max, 0.0, 1e6, true);
  range(p, "slack_weight_linear", slack_weight_linear, 0.0, 1e9);
  range(p, "slack_weight_quadratic", slack_weight_quadratic, 0.0, 1e9, true);
  range(p, "lateral_accel_max_mps2", lateral_accel_max_mps2, 0.0, 20.0, true);
  range(p, "min_distance_m", min_distance_m, 0.0, 500.0);
  range(p, "headway_s", headway_s, 0.0, 10.0);
  range(p, "standstill_distance_m", standstill_distance_m, 0.0, 100.0);
  range(p, "lateral_clearance_m", lateral_clearance_m, 0.0, 10.0);
  range(p, "distance_margin_m", distance_margin_m, 0.0, 10.0);
  range(p, "terminal_closing_time_s", terminal_closing_time_s, 0.0, 20.0);
  range(p, "max_vehicles", max_vehicles, 0, 16);
  range(p, "follow_extra_gap_m", follow_extra_gap_m, 0.0, 100.0);
  range(p, "follow_extra_headway_s", follow_extra_headway_s, 0.0, 10.0);
  range(p, "follow_time_constant_s", follow_time_constant_s, 0.0, 100.0, true);
  // Without the safety layer the fallback brakes at most at -accel_min_mps2: below the QP's own
  // bound every later QP would be infeasible through the first-step rate limit.
  range(p, "emergency_decel_mps2", emergency_decel_mps2, 0.0, 20.0, true);
  if (emergency_braking) {
    requireSetting(emergency_decel_mps2 >= -accel_min_mps2, kOwner, p + "emergency_decel_mps2",
                   emergency_decel_mps2, ">= -accel_min_mps2 (the comfort deceleration)");
  }
  range(p, "lead_brake_decel_mps2", lead_brake_decel_mps2, 0.0, 20.0, true);
  range(p, "collision_gap_m", collision_gap_m, 0.0, 100.0);
  range(p, "safety_weight", safety_weight, 0.0, 1e9, true);
  range(p, "safe_distance_weight", safe_distance_weight, 0.0, 1e9, true);
  range(p, "comfort_decel_weight", comfort_decel_weight, 0.0, 1e9, true);
  range(p, "standstill_speed_mps", standstill_speed_mps, 0.0, 5.0);
  range(p, "drive_off_speed_mps", drive_off_speed_mps, 0.0, 10.0);
  range(p, "standstill_hold_decel_mps2", standstill_hold_decel_mps2, 0.0, 20.0);
  requireSetting(prediction_substeps >= 1 && prediction_substeps <= 64 &&
                     (prediction_substeps & (prediction_substeps - 1)) == 0,
                 kOwner, p + "prediction_substeps", prediction_substeps,
                 "a power of two in [1, 64]");
  model.validate();
  qp.validate();
}

// Everything the per-step path needs, sized once.
struct MpcController::Workspace {
  detail::QpLayout layout;
  std::vector<Linearisation> lin;
  std::vector<State> c;
  detail::Condensed cd;
  detail::Plan plan;                  // the last optimal plan: warm data and the fallback's path
  std::vector<std::uint8_t> written;  // distance rows holding coefficients
  qp::QpProblem qp;
  qp::QpSolver solver;
  qp::WorkingSet warm;            // the previous working set, shifted by one step
  detail::GapReference gap;       // the gap-keeping reference's buffers
  detail::TerminalCost terminal;  // the Riccati terminal weights by speed
  MpcInput governed;              // the input with the gap-keeping reference
  Workspace(const detail::QpLayout& l, const qp::QpSettings& s)
      : layout(l), solver(l.n, 0, l.m, s), warm(l.n, l.m) {}
};

namespace {
std::shared_ptr<const PredictionModel> bicyclePrediction(const vehicle::VehicleParams& params,
                                                         const MpcSettings& settings) {
  settings.validate();
  return std::make_shared<BicyclePrediction>(params, settings.model, settings.prediction_substeps);
}
}  // namespace

MpcController::MpcController(const vehicle::VehicleParams& params, const MpcSettings& settings)
    : MpcController(params, settings, bicyclePrediction(params, settings)) {}

MpcController::MpcController(const vehicle::VehicleParams& params, const MpcSettings& settings,
                             std::shared_ptr<const PredictionModel> model)
    : model_(std::move(model)),
      own_half_width_m_(0.5 * params.chassis.width_m),
      own_front_m_(settings.gap_between_bumpers ? params.chassis.frontBumperM() : 0.0),
      own_rear_m_(settings.gap_between_bumpers ? params.chassis.rearBumperM() : 0.0),
      settings_(settings) {
  settings_.validate();
  // Never command a steering rate the vehicle's actuator cannot follow (its rate limit, when
  // the vehicle has one): the prediction would assume steering the truck does not get.
  if (params.steering.rate_limit_rad_s > 0.0) {
    settings_.steer_rate_max_rad_s =
        std::min(settings_.steer_rate_max_rad_s, params.steering.rate_limit_rad_s);
  }
  if (!model_) throw std::invalid_argument("mpc prediction model is null");
  if (model_->numStates() != kNumStates) {
    throw std::invalid_argument("mpc prediction model has " + std::to_string(model_->numStates()) +
                                " states; allowed: " + std::to_string(kNumStates));
  }
  const auto l = detail::QpLayout::make(settings_.horizon, settings_.max_vehicles);
  const int H = l.H, nu = l.nu, n = l.n, m = l.m;
  ws_ = std::make_unique<Workspace>(l, settings_.qp);
  auto& w = *ws_;
  w.lin.assign(H, Linearisation{});
  w.c.assign(H, State::Zero());
  w.cd.resize(l, settings_);
  w.plan.z.assign(H + 1, State::Zero());
  w.plan.u.assign(H, Input::Zero());
  w.written.assign(static_cast<std::size_t>(m - l.row_dist), 0);
  w.gap.resize(H);
  if (settings_.riccati_terminal_cost) w.terminal.init();
  auto& q = w.qp;
  q.H.setZero(n, n);
  q.f.setZero(n);
  q.A_eq.setZero(0, n);
  q.b_eq.setZero(0);
  q.C.setZero(m, n);
  q.l_c.setConstant(m, -kInf);
  q.u_c.setConstant(m, kInf);
  q.l.setConstant(n, -kInf);
  q.u.setConstant(n, kInf);
  // Constant structure: rate rows, slack columns, slack bounds and slack cost.
  for (int i = 0; i < H; ++i) {
    for (int j = 0; j < kNumInputs; ++j) {
      const int r = l.row_rate + kNumInputs * i + j;
      q.C(r, kNumInputs * i + j) = 1.0;
      if (i > 0) q.C(r, kNumInputs * (i - 1) + j) = -1.0;
    }
  }
  for (int s = nu; s < n; ++s) {
    q.H(s, s) = 2.0 * settings_.slack_weight_quadratic;
    q.f(s) = s < nu + kNumSlacks    ? settings_.slack_weight_linear
             : s == l.slackDecel()  ? settings_.comfort_decel_weight
             : s == l.slackSafety() ? settings_.safety_weight
                                    : settings_.safe_distance_weight;
    q.l(s) = 0.0;
  }
  // The safety layer's comfort-deceleration rows a~_i + eps_dec >= accel_min - a_ref,i.
  if (settings_.emergency_braking) {
    for (int i = 0; i < H; ++i) {
      q.C(l.row_long + 2 * i, kNumInputs * i + kAccel) = 1.0;
      q.C(l.row_long + 2 * i, l.slackDecel()) = 1.0;
    }
  }
  result_.z_pred.assign(H + 1, State::Constant(std::numeric_limits<double>::quiet_NaN()));
  result_.u_pred.assign(H, Input::Zero());
}

MpcController::~MpcController() = default;

int MpcController::numQpVariables() const {
  return ws_->layout.n;
}
int MpcController::numQpRows() const {
  return ws_->layout.m;
}
const qp::QpProblem& MpcController::lastQp() const {
  return ws_->qp;
}
const Eigen::MatrixXd& MpcController::predictionMatrix() const {
  return ws_->cd.Gamma;
}
const Eigen::VectorXd& MpcController::freeResponse() const {
  return ws_->cd.e;
}

detail::Footprint MpcController::footprint() const noexcept {
  return {own_half_width_m_, own_front_m_, own_rear_m_};
}

void MpcController::reset() noexcept {
  ws_->plan.available = false;
}

// Sizes and finiteness (never trust the caller in the loop); the used H + 1 entries of a
// vehicle's prediction finite too, its width and length not negative.
bool MpcController::inputIsValid(const MpcInput& in) const noexcept {
  const int H = settings_.horizon;
  bool ok = static_cast<int>(in.z_ref.size()) >= H + 1 &&
            static_cast<int>(in.u_ref.size()) >= H + 1 && in.z0.allFinite() &&
            in.u_prev.allFinite();
  for (int i = 0; ok && i <= H; ++i) ok = in.z_ref[i].allFinite() && in.u_ref[i].allFinite();
  for (std::size_t v = 0; ok && v < in.vehicles.size(); ++v) {
    const auto& o = in.vehicles[v];
    ok = std::isfinite(o.x_m) && std::isfinite(o.y_m) && std::isfinite(o.heading_rad) &&
         std::isfinite(o.speed_mps) && std::isfinite(o.width_m) && std::isfinite(o.length_m) &&
         std::isfinite(o.accel_mps2) && o.width_m >= 0.0 && o.length_m >= 0.0 &&
         (o.predicted_xy.empty() || static_cast<int>(o.predicted_xy.size()) >= H + 1) &&
         (!o.has_path_coordinates ||
          (std::isfinite(o.path_s_m) && std::isfinite(o.path_d_m) &&
           (o.predicted_path_s.empty() || static_cast<int>(o.predicted_path_s.size()) >= H + 1)));
    for (int k = 0; ok && k <= H && !o.predicted_xy.empty(); ++k)
      ok = o.predicted_xy[k].allFinite();
    for (int k = 0; ok && o.has_path_coordinates && k <= H && !o.predicted_path_s.empty(); ++k)
      ok = std::isfinite(o.predicted_path_s[k]);
  }
  return ok;
}

// The plan ages by one step; the QP of the next step starts cold (no warm start, linearised at
// the reference), as after a reset.
const MpcResult& MpcController::finishWithFallback(MpcStatus status, const MpcInput& in,
                                                   Clock::time_point t0) noexcept {
  auto& plan = ws_->plan;
  detail::fallback(*model_, settings_, in, footprint(), result_.u, plan,
                   status == MpcStatus::kFallback, result_);
  result_.status = status;
  if (plan.available && plan.age < settings_.horizon) ++plan.age;  // age >= H: run out
  result_.timing.total_us = microseconds(t0, Clock::now());
  return result_;
}

const MpcResult& MpcController::step(const MpcInput& given) noexcept {
  const auto t0 = Clock::now();
  auto& w = *ws_;
  const auto& s = settings_;
  result_.fallback = false;
  result_.distance_constraint_active = false;
  result_.distance_constraint_binding = false;
  result_.gap_reference_active = false;
  result_.constrained_vehicles = 0;
  result_.timing = MpcTiming{};
  if (!inputIsValid(given)) {
    result_.qp_status = qp::QpStatus::kInvalidInput;
    result_.qp_iterations = 0;
    return finishWithFallback(MpcStatus::kInvalidInput, given, t0);
  }
  // From here on every stage sees the reference the QP tracks: the given one, or the one the
  // gap-keeping reference slowed.
  result_.gap_reference_active =
      s.gap_reference && detail::gapReference(s, given, footprint(), w.gap);
  if (result_.gap_reference_active) {
    w.governed = given;
    w.governed.z_ref = std::span<const State>(w.gap.z);
    w.governed.u_ref = std::span<const Input>(w.gap.u);
  }
  const MpcInput& in = result_.gap_reference_active ? w.governed : given;

  detail::linearise(*model_, s, in, w.lin, w.c);
  const auto t1 = Clock::now();
  detail::condensePrediction(w.lin, w.c, in, w.cd);
  w.cd.full_terminal =
      s.riccati_terminal_cost && w.terminal.weight(*model_, s, in.z_ref[s.horizon], w.cd.Pf);
  detail::condenseCost(s, in, w.lin, w.cd, w.qp);
  const auto t2 = Clock::now();
  detail::inputBounds(s, in, w.layout, w.qp);
  detail::inputRateRows(s, in, w.layout, w.qp);
  detail::stateErrorRows(s, in, w.layout, w.cd, w.qp);
  detail::lateralAccelRows(*model_, s, in, w.layout, w.lin, w.cd, w.plan, w.qp);
  detail::longitudinalRows(s, in, w.layout, w.cd, w.qp);
  result_.constrained_vehicles =
      detail::distanceRows(s, in, w.layout, w.cd, w.plan, footprint(), w.written, w.qp);
  result_.distance_constraint_active = result_.constrained_vehicles > 0;
  const auto t3 = Clock::now();
  const qp::QpResult& r = detail::solve(w.layout, w.solver, w.qp, s.warm_start && w.plan.fresh(),
                                        s.warm_start_shift, w.warm);
  const auto t4 = Clock::now();
  result_.qp_status = r.status;
  result_.qp_iterations = r.iterations;
  result_.timing.linearise_us = microseconds(t0, t1);
  result_.timing.condense_us = microseconds(t1, t2);
  result_.timing.constraints_us = microseconds(t2, t3);
  result_.timing.solve_us = microseconds(t3, t4);
  // kSolved, or kSolvedInaccurate with its constraints holding (qpResultUsable); else fallback.
  if (!qpResultUsable(r, w.solver.settings()) || !r.x.allFinite())
    return finishWithFallback(MpcStatus::kFallback, in, t0);

  detail::unpack(w.layout, in, w.cd, r, result_);
  if (!s.emergency_braking) {  // the layer's slacks are not part of the problem
    result_.safety_slack = std::numeric_limits<double>::quiet_NaN();
    result_.safe_distance_slack = std::numeric_limits<double>::quiet_NaN();
  }
  result_.emergency_braking = result_.u[kAccel] < s.accel_min_mps2 - 1e-9;
  // Standstill: a plan that does not move off is replaced by holding the brake (no creep). The
  // plan itself is kept for the next step's warm start and linearisation.
  result_.standstill_hold = s.emergency_braking && in.z0[kVx] < s.standstill_speed_mps &&
                            result_.z_pred[s.horizon][kVx] < s.drive_off_speed_mps;
  if (result_.standstill_hold) {
    // Faded in as the truck comes to rest (full at v_x = 0): stepping to the hold while still
    // rolling at up to standstill_speed_mps stopped it with a jolt (2.4 m/s^2 at a plant step
    // after a 0.5 m/s^2 stop).
    const double rest = std::clamp(1.0 - in.z0[kVx] / s.standstill_speed_mps, 0.0, 1.0);
    result_.u[kAccel] = std::min(result_.u[kAccel], -rest * s.standstill_hold_decel_mps2);
  }
  std::copy(result_.z_pred.begin(), result_.z_pred.end(), w.plan.z.begin());
  std::copy(result_.u_pred.begin(), result_.u_pred.end(), w.plan.u.begin());
  w.plan.available = true;
  w.plan.age = 0;
  result_.timing.total_us = microseconds(t0, Clock::now());
  return result_;
}

}  // namespace truckmpc::mpc
