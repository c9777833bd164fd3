// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#pragma once

/// @file
/// The LTV-MPC of thesis chapter 3 and section 5.2: the prediction model (a PredictionModel,
/// prediction_model.hpp; the dynamic bicycle by default) linearised along the reference,
/// condensed into a dense QP over the input errors, solved by our QP solver.
///
/// Formulation (per control step, horizon H, sample time T_s):
///   z~_i = z_i - z_ref,i (heading wrapped to (-pi, pi]),  u~_i = u_i - u_ref,i,
///   z~_{i+1} = A_i z~_i + B_i u~_i + c_i,   A_i, B_i: discrete Jacobians at (z_ref,i, u_ref,i)
///   (eq. 3.3), c_i = f_d(z_ref,i, u_ref,i) - z_ref,i+1 (the affine residual; zero in the thesis),
///   min  sum_{i=1}^{H-1} z~_i' Q z~_i + z~_H' Q_f z~_H + sum_{i=0}^{H-1} u~_i' R u~_i
///        + sum_{i=0}^{H-1} (u_i - u_{i-1})' R_d (u_i - u_{i-1})   (R_d = 0 in the thesis)
///        + sum_s (rho_lin eps_s + rho_quad eps_s^2) (eq. 3.5, 5.5)
///   s.t. u_min <= u_i <= u_max                        (eq. 3.16, bounds on the QP variables)
///        |u_i - u_{i-1}| <= rate_max T_s, u_{-1} = input applied last                (eq. 3.19)
///        |z~_{i,s}| <= Delta_s + eps_s, i = 1..H, eps_s >= 0                          (eq. 3.22)
///        |a_y,i| <= a_y,max + eps_ay (linearised; optional)
///        gap_i >= d_min and gap_i - h_safe v_x,i >= r_safe for preceding vehicles (eq. 3.28-3.33)
///        for i = 2..H (+ a margin, and a terminal closing-speed condition at i = H)
/// The soft-constraint slacks are one per state component shared over the horizon (and one for
/// a_y): a linear weight above the largest multiplier makes the penalty exact (the soft bound is
/// met whenever it can be), at 6 + 1 extra QP variables instead of 6 H.

#include <array>
#include <chrono>
#include <limits>
#include <memory>
#include <span>
#include <vector>

#include "truckmpc/common/types.hpp"
#include "truckmpc/mpc/prediction_model.hpp"
#include "truckmpc/qp/qp_solver.hpp"
#include "truckmpc/vehicle/bicycle_model.hpp"
#include "truckmpc/vehicle/vehicle_params.hpp"

namespace truckmpc::mpc {

/// Controller settings. Defaults: thesis tables 5.2 and 5.4, horizon 18, T_s = 0.05 s.
struct MpcSettings {
  int horizon = 18;                                            ///< H, number of predicted steps [-]
  double dt_s = 0.05;                                          ///< T_s, control sample time [s]
  State q_diag = (State() << 25, 25, 5, 15, 1, 5).finished();  ///< Q (table 5.4)
  State qf_diag = (State() << 50, 50, 10, 30, 2, 10).finished();  ///< Q_f
  /// The terminal weight on z~_H. false (the default): diag(qf_diag), as the thesis. true: the
  /// solution P of
  /// the discrete algebraic Riccati equation of the prediction model linearised at straight
  /// driving at the terminal reference speed (Q = diag(q_diag), R = diag(r_diag); turned to the
  /// terminal reference heading), the infinite-horizon LQ cost-to-go: closed-loop stability
  /// above the model's critical speed with a short horizon (docs/controller.md, "Terminal
  /// cost"). Needs q_diag[0] == q_diag[1] (a position weight that does not depend on direction).
  bool riccati_terminal_cost = false;
  Input r_diag = (Input() << 1, 10).finished();  ///< R
  /// Weight on the input changes sum_i (u_i - u_{i-1})' R_d (u_i - u_{i-1}), u_{-1} = the input
  /// applied last. Default: 100 on the steering (see docs/controller.md); 0 = none, as the thesis.
  Input rate_weight_diag = (Input() << 0, 100).finished();

  double accel_min_mps2 = -1.0;       ///< a_min (table 5.2) [m/s^2]
  double accel_max_mps2 = 1.0;        ///< a_max [m/s^2]
  double steer_max_rad = 0.7;         ///< |delta| limit [rad]
  double jerk_max_mps3 = 20.0;        ///< |a_i - a_{i-1}| / T_s limit [m/s^3]
  double steer_rate_max_rad_s = 3.0;  ///< |delta_i - delta_{i-1}| / T_s limit [rad/s]
  /// Soft bounds on the state errors Delta_z (table 5.2) [m, m, rad, m/s, m/s, rad/s]; the third
  /// bounds the course error when soft_bound_course is set, the heading error otherwise.
  State state_error_max = (State() << 0.2, 0.2, 0.1, 5, 5, 5).finished();
  /// true (the default): the angle bound of state_error_max is on the course error, heading plus
  /// side slip atan(v_y / v_x), linearised at the reference: the direction the truck moves in
  /// relative to the path, which bounds the approach angle of a recovery without fighting the
  /// side slip. false: on the heading error, as the thesis (eq. 3.22). The heading a truck needs
  /// is the path's minus its side slip; where the plant's slip differs from the model's (tight
  /// bends at low speed: 0.2 rad on a 7 m radius at 3.5 m/s) an exact-penalty heading bound
  /// outranks tracking and comfort and the controller fights the slip with full-rate steering
  /// (docs/controller.md, "Soft state bounds"). The thesis' reproductions set false.
  bool soft_bound_course = true;
  bool soft_state_bounds = true;        ///< false drops eq. 3.22 altogether
  double slack_weight_linear = 1e4;     ///< rho_lin, exact-penalty weight per unit of slack
  double slack_weight_quadratic = 1e3;  ///< rho_quad

  bool lateral_accel_limit = true;  ///< soft |a_y| <= lateral_accel_max (off reproduces the thesis)
  double lateral_accel_max_mps2 = 2.0;  ///< GCDC comfort limit (table 5.3) [m/s^2]
  /// false: limit the steady part v_x psi_dot of a_y, linearised at the reference. true: limit
  /// the complete a_y = v_y_dot + v_x psi_dot, linearised along the previous plan shifted by one
  /// step (at the reference on the first step).
  bool lateral_accel_transient = false;
  /// Without lateral_accel_transient: the complete a_y from lateral_accel_transient_full_mps of
  /// reference speed up, blended in (a C^1 smoothstep of the weight on v_y_dot) from
  /// lateral_accel_transient_from_mps, the steady part alone below it [m/s]. Above the prediction
  /// model's critical speed (14.2 m/s for the thesis truck) the steady part is blind to its
  /// side-slip mode: on the bicycle plant at 25 m/s the yaw rate sat at a_y,max / v_x while v_y
  /// swung to 3 m/s and the 1 m start offset grew to 17 m; at 10 m/s it is blind to the truck's
  /// own v_y_dot when a_y reverses (3.3 m/s^2 in a 3.5 m recovery). In hairpins (3-5 m/s) the
  /// complete a_y of a model without tyre relaxation mispredicts and kept the truck from steering
  /// in. Measured choice (docs/controller.md); +inf for both = the steady part at every speed,
  /// the first design (10 and 14 m/s until 2026-12-25, before the step term).
  double lateral_accel_transient_full_mps = 10.0;
  double lateral_accel_transient_from_mps = 7.0;
  /// The a_y rows add (p - w) g (delta_i - delta_{i-1}): the jump of v_y_dot that a steering
  /// step under the zero-order hold gives before v_y and the yaw rate move (g = d v_y_dot /
  /// d delta), of which the vehicle reaches the share p within the hold (its actuator and tyre
  /// lags, PredictionModel::steeringStepShare), less the w g delta_i the row holds through v_y_dot
  /// (w its weight on v_y_dot). Without it the steady row let the steering step at its rate
  /// limit: a 3.5 m start offset at 10 m/s peaked at 7.07 m/s^2 in the four-wheel plant. false =
  /// the earlier design (docs/controller.md, "The steering step's jump").
  bool lateral_accel_steering_step = true;

  /// Safe distance d_safe = max(d_min, h_safe v + r_safe) to preceding vehicles (eq. 3.29).
  double min_distance_m = 20.0;        ///< floor (table 5.2) [m]
  double headway_s = 1.0;              ///< h_safe [s]
  double standstill_distance_m = 5.0;  ///< r_safe [m]
  double lateral_clearance_m = 0.5;    ///< y_safe: extra side clearance when passing [m]
  /// Gaps measured bumper to bumper: from our front bumper (l_f + front_overhang_m of the vehicle
  /// file ahead of the CoG; the CoG itself when the file gives no length) to the other vehicle's
  /// rear (length_m / 2 behind its centre). false: reference point to reference point, as the
  /// thesis' eq. 3.28 (x_P - x_v).
  bool gap_between_bumpers = true;
  /// Constraint tightening: from the third predicted step on, the gap must exceed d_safe by this
  /// margin, so that a small plant-model mismatch cannot push the nearly uncontrollable second
  /// step (its position depends on a_0 only through T_s^2) past d_safe and make the QP
  /// infeasible [m].
  double distance_margin_m = 0.5;
  /// Terminal condition on each constrained vehicle: gap_H - T (v_H - v_P) >= d_min + margin, so
  /// that the plan stays feasible one step later for closing speeds up to a_max T [s].
  double terminal_closing_time_s = 2.0;
  int max_vehicles = 2;  ///< surrounding vehicles handled per step [-]
  /// The gap-keeping reference (docs/controller.md, "Following"): where a preceding vehicle in
  /// our lane would bring the reference closer to it than the desired gap d_des(v) = d_safe(v) +
  /// distance_margin_m + follow_extra_gap_m + follow_extra_headway_s v, the reference is slowed
  /// along its own path (speed v_P + (gap - d_des) / follow_time_constant_s, changed at most at
  /// accel_max_mps2 up and accel_min_mps2 down, never faster than the given reference), so that
  /// steady following keeps d_des with the safe-distance rows inactive instead of riding on them.
  /// false: the reference as given (the thesis' behaviour: the safe distance alone holds the truck
  /// back).
  bool gap_reference = true;
  double follow_extra_gap_m = 1.0;      ///< [m]
  double follow_extra_headway_s = 0.3;  ///< [s]
  double follow_time_constant_s = 3.0;  ///< convergence of the gap to d_des [s]

  /// The safety layer (docs/controller.md, "Safety in traffic"). true: the safe distance (the rows
  /// above) and the comfort deceleration accel_min_mps2 are soft, with exact penalties
  /// (safe_distance_weight > comfort_decel_weight > the tracking cost); beneath them, with the
  /// larger safety_weight, a collision gap against a preceding vehicle that brakes as hard as
  /// lead_brake_decel_mps2 from now, a braking-distance terminal set and v_x >= 0 over the
  /// horizon; the QP may brake down to -emergency_decel_mps2. The QP is then feasible whatever the
  /// traffic does. false: the thesis' hard safe distance and a_min (eq. 3.16, 3.28-3.33).
  bool emergency_braking = true;
  /// The hardest braking the controller may command, in an emergency only (GCDC table 5.3; the
  /// vehicle's brakes and the road's friction must allow it); also the fallback's limit [m/s^2].
  double emergency_decel_mps2 = 4.0;
  /// The deceleration a preceding vehicle is assumed able to brake with at any moment, for the
  /// collision rows and the terminal set (GCDC table 5.3: 4 m/s^2 for every participant); a
  /// vehicle measured braking harder is assumed to go on with that. The worst case is the nearer
  /// of this braking from now and the vehicle's prediction, when one is given [m/s^2].
  double lead_brake_decel_mps2 = 4.0;
  double collision_gap_m = 1.0;  ///< the smallest gap the safety layer allows [m]
  /// Exact-penalty weights of the safety layer's slacks, per unit of slack.
  double safety_weight = 1e8;         ///< collision gap, terminal set, v_x >= 0 [per m, m/s]
  double safe_distance_weight = 1e7;  ///< safe distance d_safe [per m]
  double comfort_decel_weight = 1e4;  ///< braking harder than accel_min_mps2 [per m/s^2]
  /// Standstill: below this speed, a plan that does not move off (its speed at the end of the
  /// horizon stays below drive_off_speed_mps) is replaced by holding the brake at
  /// (1 - v_x / standstill_speed_mps) standstill_hold_decel_mps2, the whole at rest: no creep at
  /// rest, no jolt while still rolling. Safety layer only.
  double standstill_speed_mps = 0.1;        ///< [m/s]
  double drive_off_speed_mps = 0.3;         ///< [m/s]
  double standstill_hold_decel_mps2 = 1.0;  ///< [m/s^2]

  bool affine_residual = true;  ///< include c_i (false: as the thesis)
  /// Forward-Euler sub-steps per T_s of the prediction (a power of two; 1 = thesis eq. 5.2).
  /// A_i, B_i are the N-step Euler map of the model linearised at (z_ref,i, u_ref,i); c_i uses
  /// the nonlinear model. One Euler step of 50 ms is unstable for stiff tyres: with the
  /// Burckhardt slope at the static load (10-19 x table 5.1) the yaw mode has lambda T_s < -2
  /// below about 12 m/s, and the condensed Hessian's condition number reaches 1e12.
  int prediction_substeps = 8;
  vehicle::BicycleOptions model;  ///< prediction model options (heading mode, integrator)
  qp::QpSettings qp;              ///< solver settings
  bool warm_start = true;         ///< carry the QP working set from step to step
  /// Warm start from the previous working set shifted by one step (what was active at step i+1
  /// becomes active at step i) instead of as it is. Off by default: in steady following the
  /// active pattern stays where it is in the horizon, and the shifted set cost 30-48 working-set
  /// changes per step where the unshifted one needs 0 (docs/controller.md, "Warm start").
  bool warm_start_shift = false;

  /// Throws std::invalid_argument naming the field (after field_prefix, e.g. "controller.")
  /// and its value when a value is not allowed. The one definition of the allowed ranges.
  void validate(const std::string& field_prefix = "") const;
};

/// Another vehicle as the controller sees it at the current step.
struct OtherVehicle {
  double x_m = 0.0;          ///< global X of its reference point [m]
  double y_m = 0.0;          ///< global Y [m]
  double heading_rad = 0.0;  ///< heading [rad]
  double speed_mps = 0.0;    ///< speed along its heading [m/s]
  double width_m = 2.55;     ///< W_P (>= 0) [m]
  /// Body length, bumper to bumper; (x_m, y_m) is the centre of its footprint. 0 = a point (the
  /// thesis' position-to-position distance) [m].
  double length_m = 0.0;
  /// Acceleration along its heading (V2V, or a tracker's estimate) [m/s^2]. The controller
  /// predicts min(accel_mps2, 0) until standstill: a braking vehicle is predicted to go on
  /// braking, an accelerating one at constant speed.
  double accel_mps2 = 0.0;
  /// Optional predicted positions at t_0 + i T_s, i = 0..H (size H+1, finite); empty: the
  /// prediction above along its heading. Used by the nominal rows; the safety layer's worst case is
  /// the nearer of it and braking at lead_brake_decel_mps2 from now.
  std::span<const Eigen::Vector2d> predicted_xy;
  /// Optional coordinates along and across our reference path, for roads that curve (a
  /// map-matched object): path_s_m is the arc length of its centre ahead of z_ref[0] along the
  /// path, path_d_m its offset from the path (left positive). With them the controller predicts
  /// it along the path (the same motion as above, or predicted_path_s when given, size H+1) and
  /// tests lane overlap across the path; without them it works in the straight frame of the
  /// reference heading at each step (exact on a straight road; the thesis).
  bool has_path_coordinates = false;
  double path_s_m = 0.0;
  double path_d_m = 0.0;
  std::span<const double> predicted_path_s;
};

/// The data of one control step.
struct MpcInput {
  State z0;                                ///< measured or estimated state
  std::span<const State> z_ref;            ///< z_ref,i, i = 0..H (size H+1)
  std::span<const Input> u_ref;            ///< u_ref,i, i = 0..H (size H+1; the last is unused)
  Input u_prev = Input::Zero();            ///< input applied at the last step
  std::span<const OtherVehicle> vehicles;  ///< surrounding vehicles
  /// false when z0's v_y is no estimate of the truck's v_y (the kinematic EKF's l_r r): the a_y
  /// rows then take v_y_dot of the step being commanded at the previous plan's state instead of
  /// differentiating it through z0's v_y and yaw rate (docs/controller.md).
  bool lateral_velocity_estimated = true;
};

enum class MpcStatus {
  kNotRun,        ///< step() has not been called yet: u is zero, nothing else is valid
  kOptimal,       ///< QP solved, u is its first input
  kFallback,      ///< QP infeasible or failed: the documented fallback input was applied
  kInvalidInput,  ///< NaN/inf in the input data, or wrong sizes: fallback input applied
};
const char* toString(MpcStatus s) noexcept;

/// Timing of one step's phases [us].
struct MpcTiming {
  double linearise_us = 0.0;
  double condense_us = 0.0;
  double constraints_us = 0.0;
  double solve_us = 0.0;
  double total_us = 0.0;
};

/// Result of one control step. Sized at construction; step() only overwrites it. On a fallback
/// (status kFallback or kInvalidInput) the QP's diagnostics do not exist: diagnostics_valid is
/// false, objective and slacks are NaN, active_constraints is 0, and u_pred / z_pred are the
/// fallback's own input sequence and its prediction by the prediction model (z_pred NaN on
/// kInvalidInput). Before the first step, status is kNotRun.
struct MpcResult {
  MpcStatus status = MpcStatus::kNotRun;
  Input u = Input::Zero();    ///< u* to apply now
  std::vector<State> z_pred;  ///< predicted states z_0..z_H (linear prediction; see above)
  std::vector<Input> u_pred;  ///< predicted inputs u_0..u_{H-1}
  qp::QpStatus qp_status = qp::QpStatus::kNotSolved;  ///< of this step's QP
  int qp_iterations = 0;
  bool diagnostics_valid = false;  ///< objective, slacks and activity are of a QP solution
  int active_constraints = 0;      ///< active rows and bounds at the solution
  /// eps_s [units of the state]
  State state_slack = State::Constant(std::numeric_limits<double>::quiet_NaN());
  double lateral_accel_slack = std::numeric_limits<double>::quiet_NaN();  ///< eps_ay [m/s^2]
  bool distance_constraint_active = false;   ///< some preceding vehicle's gap rows were imposed
  bool distance_constraint_binding = false;  ///< and at least one of them binds at the solution
  int constrained_vehicles = 0;
  /// The command brakes harder than accel_min_mps2 (the safety layer's emergency braking).
  bool emergency_braking = false;
  bool standstill_hold = false;  ///< the brake is held at standstill (the plan did not move off)
  /// The gap-keeping reference slowed the given reference (MpcSettings::gap_reference); the QP
  /// then tracked the slowed one (z_pred, u_pred are absolute either way).
  bool gap_reference_active = false;
  /// Safety-layer slacks of the solution (0 = met; NaN on a fallback or without the layer).
  double safety_slack = std::numeric_limits<double>::quiet_NaN();         ///< [m or m/s]
  double safe_distance_slack = std::numeric_limits<double>::quiet_NaN();  ///< largest [m]
  bool fallback = false;                                        ///< the fallback input was applied
  double objective = std::numeric_limits<double>::quiet_NaN();  ///< QP objective (no constants)
  MpcTiming timing;
};

/// Whether the controller applies a QP result: kSolved, or kSolvedInaccurate with the primal
/// residual within settings.primal_tolerance (the input limits and the safe distance hold as for
/// kSolved; only stationarity, i.e. optimality, is off). Any other status, a larger primal residual
/// or a non-finite x is the fallback: constraint violations are not traded for a solution.
bool qpResultUsable(const qp::QpResult& r, const qp::QpSettings& settings) noexcept;

/// The controller: sized once; step() allocates nothing and never throws. One step runs the
/// stages linearise -> condense -> constraints -> solve -> unpack (src/mpc/detail/mpc_stages.hpp).
namespace detail {
struct Footprint;
}

class MpcController {
 public:
  /// With the dynamic bicycle model as the prediction (BicyclePrediction with settings.model and
  /// settings.prediction_substeps).
  MpcController(const vehicle::VehicleParams& params, const MpcSettings& settings);
  /// With another prediction model; params give the vehicle's width for the distance rows.
  /// Throws std::invalid_argument if the model is null or has another number of states.
  MpcController(const vehicle::VehicleParams& params, const MpcSettings& settings,
                std::shared_ptr<const PredictionModel> model);
  ~MpcController();
  MpcController(const MpcController&) = delete;
  MpcController& operator=(const MpcController&) = delete;

  /// One control step.
  const MpcResult& step(const MpcInput& input) noexcept;
  const MpcResult& result() const noexcept { return result_; }
  /// Forgets the previous solution, the fallback plan and the working set (e.g. after a reset of
  /// the plant). result() keeps the last step's values.
  void reset() noexcept;

  const MpcSettings& settings() const { return settings_; }
  int numQpVariables() const;
  int numQpRows() const;
  /// The QP of the last step (for tests and for saving it as a QPS file).
  const qp::QpProblem& lastQp() const;
  /// The condensed prediction of the last step: z~ = Gamma u~ + e (stacked z~_1..z~_H).
  const Eigen::MatrixXd& predictionMatrix() const;
  const Eigen::VectorXd& freeResponse() const;
  /// The prediction model the controller linearises.
  const PredictionModel& predictionModel() const { return *model_; }

 private:
  struct Workspace;
  std::shared_ptr<const PredictionModel> model_;
  double own_half_width_m_ = 0.0;
  double own_front_m_ = 0.0;  ///< front bumper ahead of the CoG (0: no length in the vehicle file)
  double own_rear_m_ = 0.0;   ///< rear bumper behind the CoG
  MpcSettings settings_;
  std::unique_ptr<Workspace> ws_;
  MpcResult result_;
  bool inputIsValid(const MpcInput& in) const noexcept;
  detail::Footprint footprint() const noexcept;
  const MpcResult& finishWithFallback(MpcStatus status, const MpcInput& in,
                                      std::chrono::steady_clock::time_point t0) noexcept;
};

}  // namespace truckmpc::mpc
