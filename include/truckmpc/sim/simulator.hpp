// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#pragma once

/// @file
/// The closed loop of thesis chapter 6: a plant (the bicycle model at its own step, or the
/// four-wheel plant at 1 ms) stepped continuously from start to end, never re-initialised, the
/// MPC every T_s with zero-order hold, other vehicles on scripted kinematic motion, optional
/// position noise and a start offset.

#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "truckmpc/common/types.hpp"
#include "truckmpc/mpc/mpc_controller.hpp"
#include "truckmpc/reference/lane_fit.hpp"
#include "truckmpc/reference/path.hpp"
#include "truckmpc/reference/trajectory.hpp"
#include "truckmpc/sim/estimator.hpp"
#include "truckmpc/vehicle/bicycle_model.hpp"
#include "truckmpc/vehicle/vehicle_params.hpp"

namespace truckmpc::sim {

enum class PlantKind { kBicycle, kFourWheel };
const char* toString(PlantKind p) noexcept;

/// A scripted change of another vehicle's speed: from t_s on it accelerates or brakes at
/// |accel_mps2| until it reaches speed_mps.
struct SpeedChange {
  double t_s = 0.0;         ///< start time [s]
  double speed_mps = 0.0;   ///< target speed [m/s]
  double accel_mps2 = 1.0;  ///< magnitude of the acceleration used [m/s^2]
};

/// A scripted lane change of another vehicle: from t_s on its lateral offset (to the left of its
/// initial heading) moves by offset_m over duration_s along a smooth cosine profile.
struct LaneShift {
  double t_s = 0.0;         ///< start time [s]
  double offset_m = 3.5;    ///< lateral displacement, positive to the left [m]
  double duration_s = 6.0;  ///< [s]
};

/// Stop-and-go cycles of another vehicle: from t_s on, `cycles` times: brake at decel_mps2 to
/// standstill, stand still for stop_s, accelerate at accel_mps2 to speed_mps, drive at it for
/// cruise_s. The first braking starts from the speed the script has at t_s; a speed change
/// whose time falls inside the cycles starts after them.
struct StopAndGo {
  double t_s = 0.0;         ///< start of the first braking [s]
  int cycles = 1;           ///< number of stop/restart cycles [-]
  double decel_mps2 = 2.0;  ///< braking deceleration, magnitude [m/s^2]
  double stop_s = 5.0;      ///< time at standstill per cycle [s]
  double accel_mps2 = 1.0;  ///< drive-off acceleration [m/s^2]
  double speed_mps = 10.0;  ///< speed driven off to [m/s]
  double cruise_s = 10.0;   ///< time at speed_mps before the next cycle's braking [s]
};

/// A cut-in from the adjacent lane, placed relative to the truck when it triggers: at t_s the
/// vehicle is put gap_m ahead of the truck's front bumper (bumper to bumper, along its lane's
/// line: the road's arc length, or its heading for a straight-line vehicle), at the truck's speed
/// plus relative_speed_mps, and moves from its lateral offset to lane_offset_m over duration_s
/// (the cosine profile of LaneShift). Resolved once, by the simulator, from the true truck state.
struct CutIn {
  double t_s = 0.0;                  ///< trigger time [s]
  double gap_m = 15.0;               ///< bumper-to-bumper gap at the trigger [m]
  double relative_speed_mps = -1.0;  ///< its speed minus the truck's at the trigger [m/s]
  double duration_s = 3.0;           ///< lateral move into the lane [s]
  double lane_offset_m = 0.0;  ///< lateral offset it moves to (road: from the centre line) [m]
};

/// The script of a vehicle restarted from a given state (a triggered cut-in): from t_s on, the
/// distance is measured from s_m at speed_mps, and only the speed changes starting at or after
/// t_s apply. Filled by the simulator; t_s = infinity (the default) means none.
struct ScriptRestart {
  double t_s = std::numeric_limits<double>::infinity();  ///< [s]
  double s_m = 0.0;        ///< distance along its line (road arc length) at t_s [m]
  double speed_mps = 0.0;  ///< [m/s]
};

/// Another vehicle: kinematic motion along its initial heading (a straight line from x_m, y_m),
/// or along a road (`road` non-null: its centre line, at arc length s_m and lateral offset
/// lane_offset_m), with scripted speed and lateral offset. Its position is the centre of its
/// footprint (length_m x width_m).
struct ScriptedVehicle {
  std::string name = "vehicle";
  double x_m = 0.0, y_m = 0.0;  ///< initial position of its centre (straight-line vehicle) [m]
  double heading_rad = 0.0;     ///< direction of its lane (straight-line vehicle) [rad]
  double speed_mps = 0.0;       ///< initial speed [m/s]
  double width_m = 2.55;        ///< W_P [m]
  double length_m = 4.5;        ///< body length, bumper to bumper (default: a car) [m]
  std::vector<SpeedChange> speed_changes;
  std::vector<LaneShift> lane_shifts;
  /// Non-null: the vehicle follows this road's centre line (the run's reference path); x_m,
  /// y_m and heading_rad are then unused. Its scripted distance is the road's arc length.
  std::shared_ptr<const reference::Path> road;
  double s_m = 0.0;            ///< road vehicle: arc length of its centre at t = 0 [m]
  double lane_offset_m = 0.0;  ///< road vehicle: lateral offset from the centre line, left + [m]
  std::vector<StopAndGo> stop_and_go;
  std::optional<CutIn> cut_in;
  ScriptRestart restart;  ///< set by the simulator when the cut-in triggers
};

/// The speed changes of a vehicle with its stop-and-go cycles expanded into speed changes
/// (sorted by time; the cycles' own timing is exact: braking from the scripted speed at t_s).
std::vector<SpeedChange> expandedSpeedChanges(const ScriptedVehicle& v);

/// The pose and speed of a scripted vehicle at time t.
struct VehiclePose {
  double x_m = 0.0, y_m = 0.0, heading_rad = 0.0, speed_mps = 0.0;
};
/// Evaluates the script at time t_s (closed form, piecewise; no integration drift). The pose of a
/// road vehicle is the road's point at its arc length, moved by its lateral offset along the
/// normal; its heading is the road's tangent plus the lane-change angle atan(d_lat/dt / ds/dt
/// (1 - kappa lat)) and its speed the true speed of that point. A vehicle with stop_and_go
/// expands it on every call (allocates); the simulator expands once at the start of a run.
VehiclePose poseAt(const ScriptedVehicle& v, double t_s) noexcept;

/// Distance along the vehicle's line (road arc length, or along its heading) and scripted
/// speed along it at t_s (the longitudinal part of poseAt) [m, m/s].
struct ScriptProgress {
  double s_m = 0.0, speed_mps = 0.0;
};
ScriptProgress progressAt(const ScriptedVehicle& v, double t_s) noexcept;

/// The coordinate along the vehicle's line (road arc length, or distance along its heading from
/// x_m, y_m) of the point nearest to (x_m, y_m); s_guess starts the search on a road [m].
double alongLine(const ScriptedVehicle& v, double x_m, double y_m, double s_guess_m) noexcept;

/// Triggers v's cut-in at t_s for a truck whose front bumper lies at front_s_m along the
/// vehicle's line and drives at speed_mps: sets v.restart (centre gap_m + length_m / 2 ahead of
/// the bumper, at speed_mps + relative_speed_mps, not below 0) and appends the lane shift to
/// cut_in.lane_offset_m.
void triggerCutIn(ScriptedVehicle& v, double t_s, double front_s_m, double speed_mps);

/// How the four-wheel plant realises the MPC's acceleration command a.
enum class LongitudinalInterface {
  /// Thesis section 5.1: the cruise controller gets the velocity reference v + a T_R. With a
  /// cruise controller tuned to figure 2.4 (about 20 s for a 5 m/s step) this realises only a
  /// small fraction of a within one control period (see docs/simulator.md).
  kCruiseLookahead,
  /// An acceleration interface, as production trucks have: the pedal that gives m a plus the
  /// resistances through the powertrain's own maps (feedforward), plus the cruise controller's PI
  /// on the planned speed v(t_k) + a (t - t_k). The default.
  kAccelerationFeedforward,
};
const char* toString(LongitudinalInterface i) noexcept;

/// Which cornering stiffness the controller's prediction model uses.
enum class PredictionTyres {
  /// The plant's own small-slip stiffness: table 5.1 for the bicycle plant, (c1 c2 - c3) F_z of
  /// the Burckhardt curve at the static wheel load for the four-wheel plant. The default.
  kMatched,
  /// Always table 5.1 (the thesis, whose four-wheel tyres are 10-19 times stiffer than that).
  kTable51,
};
const char* toString(PredictionTyres t) noexcept;

/// The estimator between the noisy sensors and the controller (RunSpec::estimator).
enum class EstimatorKind {
  /// The thesis (section 6.2): the controller sees the noisy X, Y, and the true psi, v_x, v_y, r.
  kNone,
  /// A scalar Kalman filter per axis that dead-reckons X, Y from odometry (the true v_x, v_y
  /// with white noise of odometry_std_mps, and the true heading) and corrects with the noisy
  /// positions; psi, v_x, v_y, r stay the true ones (scenario name "kalman", also
  /// "odometry_kalman").
  kOdometryKalman,
  /// The EKF of truckmpc/sim/estimator.hpp: GNSS at its own rate, wheel speed and a biased gyro
  /// (RunSpec::sensors); the controller sees its X, Y, psi, v_x, v_y, r (scenario name "ekf").
  kEkf,
  /// The DynamicEkf of truckmpc/sim/estimator.hpp: the same sensors, v_y and r as states of
  /// the controller's single-track model driven by the steering command, the gyro as a
  /// measurement (scenario name "ekf_dynamic"). The default (docs/estimator.md: nearer the
  /// truth than kEkf at every noise level of scenarios/noise.yaml).
  kEkfDynamic,
};
const char* toString(EstimatorKind e) noexcept;

/// Everything that defines one closed-loop run.
struct RunSpec {
  std::string name = "run";
  PlantKind plant = PlantKind::kFourWheel;
  double duration_s = 30.0;  ///< simulated time [s]
  /// Bicycle plant: its own integration step and integrator (default: RK4 at 10 ms, more
  /// accurate than the controller's Euler prediction at 50 ms; Euler at 50 ms is the thesis').
  double bicycle_dt_s = 0.01;
  vehicle::Integrator bicycle_integrator = vehicle::Integrator::kRk4;
  /// Heading integration of the plant (both plants).
  vehicle::HeadingMode plant_heading = vehicle::HeadingMode::kYawRateState;
  /// Four-wheel plant: the MPC's acceleration a becomes the cruise controller's velocity
  /// reference v + a T_R (thesis section 5.1) [s].
  double cruise_lookahead_s = 0.5;
  LongitudinalInterface longitudinal = LongitudinalInterface::kAccelerationFeedforward;
  PredictionTyres prediction_tyres = PredictionTyres::kMatched;
  /// Optional steering actuator limited to this rate [rad/s]; 0 = ideal (delta applied directly).
  double steering_actuator_rate_rad_s = 0.0;
  /// White Gaussian noise of the measured X and Y (the GNSS position) [m]; 0 = the controller
  /// sees the exact state (no sensors, no estimator).
  double position_noise_std_m = 0.0;
  std::uint64_t seed = 1;  ///< seed of the noise
  /// What stands between the sensors and the controller when position_noise_std_m > 0
  /// (docs/estimator.md); the dynamic EKF by default.
  EstimatorKind estimator = EstimatorKind::kEkfDynamic;
  /// The sensors of the EKF (its GNSS position noise is position_noise_std_m).
  SensorSpec sensors;
  double odometry_std_mps = 0.05;  ///< kOdometryKalman: odometry speed noise per axis [m/s]
  /// Start this far to the left of the path (negative: right), perpendicular to it [m].
  double initial_lateral_offset_m = 0.0;
  /// Start with the body turned this far from the reference's heading (left positive), the
  /// velocity in the body frame kept [rad].
  double initial_heading_error_rad = 0.0;
  /// Other vehicles: the controller predicts them at constant velocity, or (true) is told their
  /// scripted future (perfect V2V).
  bool vehicles_prediction_scripted = false;
  /// Re-timing of the reference behind other vehicles (docs/simulator.md): once a vehicle has
  /// held us back (a distance row binding, a fallback step, or the command more than 0.1 m/s^2
  /// below the reference's acceleration while a distance row is imposed), the reference clock is
  /// re-anchored at every later step to the sample nearest to our position along the track
  /// (backwards and forwards, never past k), so that the reference never asks for more than the
  /// profile's speed there (no catch-up). A run in which no vehicle held us back keeps the clock
  /// k. Off: the thesis' fixed timing, whose growing position error fights the distance
  /// constraint.
  bool retime_behind_vehicle = true;
  /// Once re-anchored, the horizon's reference is re-planned from where we are
  /// (reference::replannedWindow: the profile's speed at most, from our speed up at a_max, the
  /// yaw rate and steering of that speed); false: the time-indexed samples from the anchored
  /// clock (the thesis' traffic scenarios keep it, for their figures).
  bool replan_reference = true;
  /// Validated and kept for scenario files that set it; the re-anchoring (nearest sample) no
  /// longer uses a threshold [m].
  double retime_threshold_m = 0.5;
  std::vector<ScriptedVehicle> vehicles;
  mpc::MpcSettings controller;
  /// Also record, at every control step, the controller's predicted positions and the other
  /// vehicles' poses (RunResult::predicted_xy, vehicle_poses; for the browser replay,
  /// docs/replay.md). Their storage is allocated once before the loop; off, nothing is recorded.
  bool record_replay = false;
  /// The map's lane centre as the map gives it (a CSV centre line, an OpenDRIVE lane), or null:
  /// the lane error (RunMetrics::lane) is the distance of the plant's true X, Y (the CoG, the
  /// point the controller tracks) to it, at every control step.
  std::shared_ptr<const reference::Polyline> map_centre;
  /// The map's undrivable sections (arc length along map_centre, widened as the fit's drivable
  /// deviation is: by two station spacings): RunMetrics::lane_error_max_drivable_m leaves them out.
  std::vector<reference::MapInterval> map_undrivable_s_m;

  /// Throws std::invalid_argument naming the field when a value is not allowed.
  void validate() const;
};

/// One control instant of the trace.
struct TraceRow {
  double t_s = 0.0;
  State z;      ///< true plant state
  State z_ref;  ///< reference
  Input u;      ///< command applied (held for T_s)
  Input u_ref;
  double lateral_error_m = 0.0;       ///< across the reference heading, left positive
  double longitudinal_error_m = 0.0;  ///< along the reference heading, ahead positive
  double lateral_accel_mps2 = 0.0;    ///< plant's true acceleration across its heading
  double long_accel_mps2 = 0.0;       ///< plant's true acceleration along its heading
  /// Gap to the constraining vehicle with the least margin, as the controller counts it: bumper
  /// to bumper with controller.gap_between_bumpers, centre to centre otherwise [m]
  double gap_m = NAN;
  double d_safe_m = NAN;  ///< the safe distance that applied to it
  double controller_step_us =
      0.0;            ///< wall time of the whole controller step (not only the QP) [us]
  int qp_status = 0;  ///< qp::QpStatus as int
  int qp_iterations = 0;
  bool fallback = false;
  int gear = 0;               ///< four-wheel plant's gear, 0 for the bicycle
  bool in_manoeuvre = false;  ///< inside the manoeuvre window of the reference
};

/// Summary statistics of a set of numbers.
struct Stats {
  double mean = 0.0, median = 0.0, p99 = 0.0, max = 0.0;
};
Stats statsOf(std::vector<double> v);

/// Error metrics over a window (thesis table 6.1: mean of absolute values and maximum).
struct ErrorMetrics {
  double lateral_mean_m = 0.0, lateral_max_m = 0.0;
  double longitudinal_mean_m = 0.0, longitudinal_max_m = 0.0;
  int samples = 0;
};

/// How good the state the controller saw was, against the plant's truth at every control
/// instant (NaN without noise), and the EKF's innovations (empty for the other estimators).
struct EstimationMetrics {
  double position_rms_m = NAN;            ///< |(X, Y) seen - true| [m]
  double cross_track_rms_m = NAN;         ///< its component across the true heading [m]
  double heading_rms_rad = NAN;           ///< psi seen - true, wrapped [rad]
  double speed_rms_mps = NAN;             ///< v_x seen - true [m/s]
  double yaw_rate_rms_rad_s = NAN;        ///< r seen - true [rad/s]
  InnovationStats gnss_position;          ///< EKF: the position updates
  InnovationStats gnss_heading;           ///< EKF: the heading updates (dim 1)
  InnovationStats gyro;                   ///< dynamic EKF: the gyro updates (dim 1)
  int odometry_skipped = 0;               ///< EKF: non-finite odometry values replaced [-]
  double gyro_bias_true_rad_s = NAN;      ///< EKF: the simulated bias at the end [rad/s]
  double gyro_bias_estimate_rad_s = NAN;  ///< EKF: its estimate at the end [rad/s]
  double gyro_bias_std_rad_s = NAN;       ///< EKF: the estimate's standard deviation [rad/s]
  double wheel_gain_true = NAN;           ///< EKF: 1 / (1 + scale error) [-]
  double wheel_gain_estimate = NAN;       ///< EKF: its estimate at the end [-]
};

/// The metrics of one run (summary.json).
struct RunMetrics {
  ErrorMetrics all;
  ErrorMetrics manoeuvre;  ///< the lane change or turn only (samples 0 if none)
  double speed_error_max_mps = 0.0;
  double max_lateral_accel_mps2 = 0.0;   ///< plant truth, over every plant step
  double max_abs_long_accel_mps2 = 0.0;  ///< plant truth, over every plant step
  double max_jerk_mps3 = 0.0;            ///< of the plant's longitudinal acceleration at T_s
  /// Largest |delta_k - delta_{k-1}| / T_s of the steering command [rad/s].
  double max_steer_rate_rad_s = 0.0;
  EstimationMetrics estimation;  ///< the state the controller saw against the truth
  /// Largest |LTR| of either axle over every plant step (four-wheel plant with load transfer;
  /// 0 otherwise); 1 = a wheel lifted [-].
  double max_load_transfer_ratio = 0.0;
  int wheel_lift_steps = 0;           ///< plant steps with a wheel off the ground
  double max_roll_rad = 0.0;          ///< largest |roll angle| over every plant step [rad]
  double min_gap_m = NAN;             ///< while the safe-distance rule applies
  double min_gap_margin_m = NAN;      ///< min(gap - d_safe) while it applies
  int safe_distance_violations = 0;   ///< control instants with gap < d_safe
  double time_to_trajectory_s = NAN;  ///< after which |lateral error| < 0.1 m for good
  // Safety in traffic, plant truth at every plant step (filled by the simulator).
  int collisions = 0;                    ///< other vehicles our footprint overlapped
  double first_collision_s = NAN;        ///< time of the first overlap; the run ends there
  double min_time_to_collision_s = NAN;  ///< min bumper gap / closing speed, while closing [s]
  double min_bumper_gap_m = NAN;         ///< min bumper-to-bumper gap along the path, our lane [m]
  double emergency_braking_s = 0.0;      ///< time with the command below accel_min_mps2 [s]
  double min_speed_mps = NAN;            ///< smallest plant v_x; negative = it reversed [m/s]
  /// Distance of the plant's CoG to the map's lane centre (RunSpec::map_centre), projected on
  /// the map polyline at every control step: mean and max [m]; NaN without a map.
  double lane_error_mean_m = NAN, lane_error_max_m = NAN;
  /// The lane error max outside the map's undrivable sections (RunSpec::map_undrivable_s_m):
  /// where the map is tighter than the truck can steer, the reference leaves the lane centre by
  /// the deviation the loader reports, and the lane error there is that deviation's [m].
  double lane_error_max_drivable_m = NAN;
  int qp_failures = 0;
  int fallback_steps = 0;
  Stats controller_step_us;
  double sim_wall_time_s = 0.0;
  double real_time_factor = 0.0;  ///< simulated time / wall time
  int control_steps = 0;
};

/// Computes the metrics of a trace (one function for every run); with a map, the lane error too.
RunMetrics computeMetrics(const std::vector<TraceRow>& trace, double dt_s,
                          const reference::Polyline* map_centre = nullptr,
                          std::span<const reference::MapInterval> map_undrivable_s_m = {});

/// How a run ended.
enum class RunEnd {
  kCompleted,  ///< the whole duration was simulated
  kCollision,  ///< our footprint overlapped another vehicle's: the run stopped there
};
const char* toString(RunEnd e) noexcept;

/// The outcome of a run.
struct RunResult {
  RunSpec spec;
  RunEnd end = RunEnd::kCompleted;
  std::vector<TraceRow> trace;
  RunMetrics metrics;
  /// With spec.record_replay: the controller's predicted X, Y of z_0..z_H at every control step,
  /// step k's at [k (H+1), (k+1) (H+1)) (size trace.size() (H+1)); empty otherwise [m].
  std::vector<Eigen::Vector2d> predicted_xy;
  /// With spec.record_replay: the other vehicles' true poses (their scripts, cut-ins resolved)
  /// at every control step, step k's at [k V, (k+1) V) for V = spec.vehicles.size(); empty
  /// otherwise.
  std::vector<VehiclePose> vehicle_poses;
};

/// Called after every control step with the step index and its QP (for --dump-qp).
using QpObserver = std::function<void(int step, const qp::QpProblem& problem)>;

/// The parameters of the controller's prediction model (and of a dynamic steady-state
/// reference) for a run: the plant's own small-slip tyre stiffness, or table 5.1; no tyre
/// relaxation and no steering-actuator lag on the bicycle plant, which has neither.
vehicle::VehicleParams predictionParams(const vehicle::VehicleParams& params, PlantKind plant,
                                        PredictionTyres tyres);

/// The plant's initial state: the reference's first sample, moved initial_lateral_offset_m to
/// the left of it and turned by initial_heading_error_rad. noexcept.
State initialState(const reference::Trajectory& trajectory, const RunSpec& spec) noexcept;

/// Empty when z0 is a physical start for this truck, else what is wrong, in one phrase: a value
/// not finite; v_x outside [0, 60] m/s; a side velocity |v_y| > max(0.5 m/s, tan(15 deg) v_x) (a
/// truck body skidding sideways); a yaw rate |r| > 1.5 v_x tan(delta_max) / L + 0.05 rad/s (50 %
/// beyond what the steering can turn at that speed).
std::string initialStateProblem(const State& z0, const vehicle::VehicleParams& params,
                                double steer_max_rad);

/// Runs one closed loop. Throws std::invalid_argument for a bad spec or a reference shorter
/// than the run plus one horizon; the loop itself never throws.
RunResult run(const vehicle::VehicleParams& params, const reference::Trajectory& trajectory,
              const RunSpec& spec, const QpObserver& observer = {});

}  // namespace truckmpc::sim
