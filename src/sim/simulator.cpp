// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#include "truckmpc/sim/simulator.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <sstream>
#include <stdexcept>
#include <type_traits>

#include "sim/detail/estimator.hpp"
#include "sim/detail/plants.hpp"
#include "sim/detail/safety.hpp"
#include "truckmpc/common/validation.hpp"
#include "truckmpc/vehicle/four_wheel_plant.hpp"

namespace truckmpc::sim {

namespace {

void require(bool ok, const std::string& field, double value, const std::string& allowed) {
  requireSetting(ok, "run setting", field, value, allowed);
}

}  // namespace

const char* toString(PlantKind p) noexcept {
  return p == PlantKind::kBicycle ? "bicycle" : "four_wheel";
}
const char* toString(LongitudinalInterface i) noexcept {
  return i == LongitudinalInterface::kCruiseLookahead ? "cruise_lookahead"
                                                      : "acceleration_feedforward";
}
const char* toString(RunEnd e) noexcept {
  return e == RunEnd::kCompleted ? "completed" : "collision";
}
const char* toString(EstimatorKind e) noexcept {
  switch (e) {
    case EstimatorKind::kNone:
      return "none";
    case EstimatorKind::kOdometryKalman:
      return "kalman";
    case EstimatorKind::kEkf:
      return "ekf";
    case EstimatorKind::kEkfDynamic:
      return "ekf_dynamic";
  }
  return "?";
}
const char* toString(PredictionTyres t) noexcept {
  return t == PredictionTyres::kMatched ? "matched" : "table_5_1";
}

void RunSpec::validate() const {
  require(std::isfinite(duration_s) && duration_s > 0.0 && duration_s <= 3600.0, "duration_s",
          duration_s, "(0, 3600] s");
  require(std::isfinite(bicycle_dt_s) && bicycle_dt_s > 0.0 && bicycle_dt_s <= controller.dt_s,
          "bicycle_dt_s", bicycle_dt_s, "(0, controller dt_s]");
  require(
      std::isfinite(cruise_lookahead_s) && cruise_lookahead_s > 0.0 && cruise_lookahead_s <= 5.0,
      "cruise_lookahead_s", cruise_lookahead_s, "(0, 5] s");
  require(std::isfinite(steering_actuator_rate_rad_s) && steering_actuator_rate_rad_s >= 0.0 &&
              steering_actuator_rate_rad_s <= 10.0,
          "steering_actuator_rate_rad_s", steering_actuator_rate_rad_s,
          "[0, 10] rad/s (0: the vehicle file's actuator)");
  require(std::isfinite(position_noise_std_m) && position_noise_std_m >= 0.0 &&
              position_noise_std_m <= 10.0,
          "position_noise_std_m", position_noise_std_m, "[0, 10] m");
  require(
      std::isfinite(retime_threshold_m) && retime_threshold_m >= 0.0 && retime_threshold_m <= 100.0,
      "retime_threshold_m", retime_threshold_m, "[0, 100] m");
  require(std::isfinite(odometry_std_mps) && odometry_std_mps >= 0.0 && odometry_std_mps <= 5.0,
          "odometry_std_mps", odometry_std_mps, "[0, 5] m/s");
  sensors.validate();
  require(std::isfinite(initial_lateral_offset_m) && std::abs(initial_lateral_offset_m) <= 20.0,
          "initial_lateral_offset_m", initial_lateral_offset_m, "[-20, 20] m");
  require(std::isfinite(initial_heading_error_rad) && std::abs(initial_heading_error_rad) <= kPi,
          "initial_heading_error_rad", initial_heading_error_rad, "[-pi, pi] rad");
  for (const auto& v : vehicles) {
    const std::string f = "vehicles." + v.name;
    require(std::isfinite(v.x_m), f + ".x_m", v.x_m, "a finite number");
    require(std::isfinite(v.y_m), f + ".y_m", v.y_m, "a finite number");
    require(std::isfinite(v.heading_rad), f + ".heading", v.heading_rad, "a finite number");
    require(std::isfinite(v.speed_mps) && v.speed_mps >= 0.0, f + ".speed_mps", v.speed_mps,
            ">= 0 m/s");
    require(std::isfinite(v.width_m) && v.width_m > 0.0 && v.width_m < 5.0, f + ".width_m",
            v.width_m, "(0, 5) m");
    require(std::isfinite(v.length_m) && v.length_m >= 0.0 && v.length_m <= 30.0, f + ".length_m",
            v.length_m, "[0, 30] m");
    require(std::isfinite(v.s_m) && std::abs(v.s_m) <= 1e6, f + ".s_m", v.s_m, "[-1e6, 1e6] m");
    require(std::isfinite(v.lane_offset_m) && std::abs(v.lane_offset_m) <= 20.0,
            f + ".lane_offset_m", v.lane_offset_m, "[-20, 20] m");
    for (const auto& g : v.stop_and_go) {
      const std::string e = f + ".events.stop_and_go";
      require(std::isfinite(g.t_s) && g.t_s >= 0.0, e + ".t_s", g.t_s, ">= 0 s");
      require(g.cycles >= 1 && g.cycles <= 1000, e + ".cycles", g.cycles, "[1, 1000]");
      require(std::isfinite(g.decel_mps2) && g.decel_mps2 > 0.0, e + ".decel_mps2", g.decel_mps2,
              "> 0 m/s^2");
      require(std::isfinite(g.accel_mps2) && g.accel_mps2 > 0.0, e + ".accel_mps2", g.accel_mps2,
              "> 0 m/s^2");
      require(std::isfinite(g.stop_s) && g.stop_s >= 0.0, e + ".stop_s", g.stop_s, ">= 0 s");
      require(std::isfinite(g.cruise_s) && g.cruise_s >= 0.0, e + ".cruise_s", g.cruise_s,
              ">= 0 s");
      require(std::isfinite(g.speed_mps) && g.speed_mps >= 0.0, e + ".speed_mps", g.speed_mps,
              ">= 0 m/s");
    }
    if (v.cut_in) {
      const std::string e = f + ".events.cut_in";
      const CutIn& c = *v.cut_in;
      require(std::isfinite(c.t_s) && c.t_s >= 0.0, e + ".t_s", c.t_s, ">= 0 s");
      require(std::isfinite(c.gap_m) && c.gap_m >= 0.0, e + ".gap_m", c.gap_m, ">= 0 m");
      require(std::isfinite(c.relative_speed_mps), e + ".relative_speed_mps", c.relative_speed_mps,
              "a finite number");
      require(std::isfinite(c.duration_s) && c.duration_s > 0.0, e + ".duration_s", c.duration_s,
              "> 0 s");
      require(std::isfinite(c.lane_offset_m) && std::abs(c.lane_offset_m) <= 20.0,
              e + ".lane_offset_m", c.lane_offset_m, "[-20, 20] m");
    }
    for (const auto& c : v.speed_changes) {
      const std::string g = f + ".speed_changes";
      require(std::isfinite(c.t_s) && c.t_s >= 0.0, g + ".t_s", c.t_s, ">= 0 s");
      require(std::isfinite(c.speed_mps) && c.speed_mps >= 0.0, g + ".speed_mps", c.speed_mps,
              ">= 0 m/s");
      require(std::isfinite(c.accel_mps2) && c.accel_mps2 > 0.0, g + ".accel_mps2", c.accel_mps2,
              "> 0 m/s^2");
    }
    for (const auto& l : v.lane_shifts) {
      const std::string g = f + ".lane_changes";
      require(std::isfinite(l.t_s) && l.t_s >= 0.0, g + ".t_s", l.t_s, ">= 0 s");
      require(std::isfinite(l.offset_m), g + ".offset_m", l.offset_m, "a finite number");
      require(std::isfinite(l.duration_s) && l.duration_s > 0.0, g + ".duration_s", l.duration_s,
              "> 0 s");
    }
  }
  controller.validate();
}

vehicle::VehicleParams predictionParams(const vehicle::VehicleParams& params, PlantKind plant,
                                        PredictionTyres tyres) {
  vehicle::VehicleParams prediction = params;
  if (plant == PlantKind::kFourWheel && tyres == PredictionTyres::kMatched) {
    const vehicle::FourWheelPlant probe(params);
    prediction.chassis.cornering_stiffness_front_n_rad = probe.corneringStiffnessFrontNRad();
    prediction.chassis.cornering_stiffness_rear_n_rad = probe.corneringStiffnessRearNRad();
  }
  // The bicycle plant's tyre force follows the slip at once and its steering the command (the
  // vehicle's actuator lag is the four-wheel plant's): neither lag for the a_y rows.
  if (plant == PlantKind::kBicycle) {
    prediction.tyre.relaxation_length_m = 0.0;
    prediction.steering.time_constant_s = 0.0;
    prediction.steering.rate_limit_rad_s = 0.0;
  }
  return prediction;
}

namespace {

// The number of control steps of the run; throws when the reference does not fit it.
int checkedSteps(const RunSpec& spec, const reference::Trajectory& ref) {
  spec.validate();
  const double dt = spec.controller.dt_s;
  const int H = spec.controller.horizon;
  const int steps = static_cast<int>(std::floor(spec.duration_s / dt + 1e-9));
  if (std::abs(ref.dt_s - dt) > 1e-12) {
    throw std::invalid_argument("reference sample time " + std::to_string(ref.dt_s) +
                                " s differs from the controller's dt_s " + std::to_string(dt) +
                                " s");
  }
  if (ref.size() < steps + H + 1) {
    throw std::invalid_argument("reference has " + std::to_string(ref.size()) +
                                " samples; the run needs " + std::to_string(steps + H + 1) +
                                " (duration / dt + horizon + 1)");
  }
  return steps;
}

// The other vehicles at time t as the controller sees them (constant-velocity prediction by the
// controller, or their scripted future with perfect V2V).
void updateVehicles(const RunSpec& spec, const std::vector<ScriptedVehicle>& traffic, double t,
                    std::vector<mpc::OtherVehicle>& others,
                    std::vector<std::vector<Eigen::Vector2d>>& predicted) {
  const int H = spec.controller.horizon;
  const double dt = spec.controller.dt_s;
  for (std::size_t v = 0; v < others.size(); ++v) {
    const VehiclePose p = poseAt(traffic[v], t);
    auto& o = others[v];
    o.x_m = p.x_m;
    o.y_m = p.y_m;
    o.heading_rad = p.heading_rad;
    o.speed_mps = p.speed_mps;
    o.width_m = traffic[v].width_m;
    o.length_m = traffic[v].length_m;
    // Its acceleration (V2V; a tracker's estimate): the script's, by a 10 ms backward difference
    // (0 just after a cut-in placed it: its script restarts there).
    const bool just_placed = traffic[v].restart.t_s > t - 0.01 && traffic[v].restart.t_s <= t;
    o.accel_mps2 = t > 0.0 && !just_placed
                       ? (p.speed_mps - poseAt(traffic[v], t - 0.01).speed_mps) / 0.01
                       : 0.0;
    if (spec.vehicles_prediction_scripted) {
      for (int i = 0; i <= H; ++i) {
        const VehiclePose q = poseAt(traffic[v], t + i * dt);
        predicted[v][i] = Eigen::Vector2d(q.x_m, q.y_m);
      }
      o.predicted_xy = predicted[v];
    }
  }
}

// Road vehicles in our reference path's coordinates (MpcInput's OtherVehicle::path_s_m,
// path_d_m, predicted_path_s): the arc length of its centre ahead of the reference point kr, and
// its offset across the road less the reference point's own offset (the reference follows the
// same road). In a bend the straight frame of the reference heading would put a vehicle 30 m
// ahead metres to the side, out of our lane.
void pathCoordinates(const RunSpec& spec, const std::vector<ScriptedVehicle>& traffic, double t,
                     const State& zr, double s_ref, std::vector<mpc::OtherVehicle>& others,
                     std::vector<std::vector<double>>& predicted_s) {
  const int H = spec.controller.horizon;
  const double dt = spec.controller.dt_s;
  auto across = [](const reference::PathPoint& q, double x, double y) {
    return -std::sin(q.heading_rad) * (x - q.x_m) + std::cos(q.heading_rad) * (y - q.y_m);
  };
  for (std::size_t v = 0; v < others.size(); ++v) {
    const ScriptedVehicle& sv = traffic[v];
    auto& o = others[v];
    o.has_path_coordinates = sv.road != nullptr;
    if (!o.has_path_coordinates) continue;
    const double s_own_ref = alongLine(sv, zr[kX], zr[kY], s_ref);
    const double s_veh = alongLine(sv, o.x_m, o.y_m, progressAt(sv, t).s_m);
    o.path_s_m = s_veh - s_own_ref;
    o.path_d_m =
        across(sv.road->at(s_veh), o.x_m, o.y_m) - across(sv.road->at(s_own_ref), zr[kX], zr[kY]);
    if (spec.vehicles_prediction_scripted) {
      for (int i = 0; i <= H; ++i) predicted_s[v][i] = progressAt(sv, t + i * dt).s_m - s_own_ref;
      o.predicted_path_s = predicted_s[v];
    }
  }
}

// The safe-distance rule at the plant: the vehicle ahead that overlaps laterally (eq. 3.30)
// with the least margin gap - d_safe goes into row.gap_m and row.d_safe_m. The gap is the
// controller's: bumper to bumper (own_front_m, the other's length_m / 2) when
// cs.gap_between_bumpers, centre to centre otherwise.
void measureGap(const State& z, const std::vector<mpc::OtherVehicle>& others,
                const mpc::MpcSettings& cs, double own_half_width, double own_front_m,
                TraceRow& row) {
  const double cp = std::cos(z[kPsi]), sp = std::sin(z[kPsi]);
  for (const auto& o : others) {
    const double dx = o.x_m - z[kX], dy = o.y_m - z[kY];
    const double x_rel = cp * dx + sp * dy, y_rel = -sp * dx + cp * dy;
    const bool applies =
        x_rel > 0.0 && std::abs(y_rel) < 0.5 * o.width_m + own_half_width + cs.lateral_clearance_m;
    if (!applies) continue;
    const double gap = cs.gap_between_bumpers ? x_rel - own_front_m - 0.5 * o.length_m : x_rel;
    const double d_safe =
        std::max(cs.min_distance_m, cs.headway_s * z[kVx] + cs.standstill_distance_m);
    if (!std::isfinite(row.gap_m) || gap - d_safe < row.gap_m - row.d_safe_m) {
      row.gap_m = gap;
      row.d_safe_m = d_safe;
    }
  }
}

// One row of the trace: the true state against the reference at the reference clock kr.
TraceRow traceRow(double t, const State& z, const reference::Trajectory& ref, int kr,
                  const mpc::MpcResult& r, const detail::Plant& plant) {
  TraceRow row;
  row.t_s = t;
  row.z = z;
  row.z_ref = ref.z[kr];
  row.u = r.u;
  row.u_ref = ref.u[kr];
  const double c = std::cos(ref.z[kr][kPsi]), s = std::sin(ref.z[kr][kPsi]);
  const double ex = z[kX] - ref.z[kr][kX], ey = z[kY] - ref.z[kr][kY];
  row.longitudinal_error_m = c * ex + s * ey;
  row.lateral_error_m = -s * ex + c * ey;
  row.lateral_accel_mps2 = plant.lateralAccel();
  row.long_accel_mps2 = plant.longAccel();
  row.controller_step_us = r.timing.total_us;
  row.qp_status = static_cast<int>(r.qp_status);
  row.qp_iterations = r.qp_iterations;
  row.fallback = r.fallback;
  row.gear = plant.gear();
  row.in_manoeuvre =
      ref.manoeuvre_begin >= 0 && kr >= ref.manoeuvre_begin && kr < ref.manoeuvre_end;
  return row;
}

// Triggers the cut-ins due at control instant t from the true truck state (front bumper and
// speed), once each.
void triggerCutIns(std::vector<ScriptedVehicle>& traffic, double t, const State& z,
                   const detail::TruckBody& body, double s_guess_m) {
  for (auto& v : traffic) {
    if (!v.cut_in || std::isfinite(v.restart.t_s) || t < v.cut_in->t_s - 1e-9) continue;
    const double fx = z[kX] + body.front_m * std::cos(z[kPsi]);
    const double fy = z[kY] + body.front_m * std::sin(z[kPsi]);
    triggerCutIn(v, t, alongLine(v, fx, fy, s_guess_m + body.front_m), z[kVx]);
  }
}

// The reference sample in [0, k] nearest to our position along the track, searched from kr
// (re-anchoring after being held back: the reference never runs ahead of us to be caught up).
int anchoredSample(const reference::Trajectory& ref, const State& z, int kr, int k) {
  auto along = [&](int i) {
    return std::cos(ref.z[i][kPsi]) * (z[kX] - ref.z[i][kX]) +
           std::sin(ref.z[i][kPsi]) * (z[kY] - ref.z[i][kY]);
  };
  kr = std::clamp(kr, 0, k);
  while (kr > 0 && along(kr) < 0.0) --kr;
  while (kr < k && along(kr + 1) >= 0.0) ++kr;
  if (kr < k && std::abs(along(kr + 1)) < std::abs(along(kr))) ++kr;
  return kr;
}

// Step k's predicted positions and vehicle poses into the run's preallocated recordings.
void recordReplay(int k, const mpc::MpcResult& r, const std::vector<mpc::OtherVehicle>& others,
                  RunResult& out) noexcept {
  const std::size_t n = r.z_pred.size();
  if ((k + 1) * n > out.predicted_xy.size()) return;
  for (std::size_t i = 0; i < n; ++i) {
    out.predicted_xy[k * n + i] = Eigen::Vector2d(r.z_pred[i][kX], r.z_pred[i][kY]);
  }
  const std::size_t v_count = others.size();
  for (std::size_t v = 0; v < v_count; ++v) {
    const auto& o = others[v];
    out.vehicle_poses[k * v_count + v] = {o.x_m, o.y_m, o.heading_rad, o.speed_mps};
  }
}
// The EKF stage of a run: the simulated sensors at their rates (odometry after the plant steps,
// GNSS at the control instants) and the filter between them and the controller. Filter: Ekf
// (kinematic, the odometry as its input) or DynamicEkf (single-track, the gyro as a measurement
// and the steering command as an input).
template <class Filter>
class EkfStage {
  static constexpr bool kDynamic = std::is_same_v<Filter, DynamicEkf>;

 public:
  EkfStage(const vehicle::VehicleParams& params, const RunSpec& spec)
      : spec_(spec.sensors),
        sensors_(spec.sensors, spec.position_noise_std_m, spec.seed),
        ekf_(make(params, spec)),
        odo_dt_(1.0 / spec.sensors.imu_rate_hz),
        gnss_dt_(1.0 / spec.sensors.gnss_rate_hz),
        lr_m_(params.chassis.lr_m) {}

  // The steering command applied from now on (the dynamic filter's input) [rad].
  void setSteering(double steer_rad) noexcept { steer_rad_ = steer_rad; }

  // The odometry is sampled at every multiple of its period (or at every plant step when the
  // plant's step is longer) and propagates the filter.
  void afterPlantStep(double t_s, const State& truth) noexcept {
    if (t_s < next_odo_ - kTimeEps) return;
    odometry(sensors_.odometry(truth, t_s - last_odo_), t_s - last_odo_);
    last_odo_ = t_s;
    while (next_odo_ <= t_s + kTimeEps) next_odo_ += odo_dt_;
  }

  // The state the controller sees at t_s: a GNSS fix when one is due (the first starts the
  // filter, with the map's heading map_heading_rad unless the receiver gives one).
  State atControlInstant(double t_s, const State& truth, double map_heading_rad) noexcept {
    if (!started_) {
      // The first sample: v_x and r now (not summed: the mean below is over a period's samples).
      const OdometrySample o = sensors_.odometry(truth, 0.0);
      if constexpr (kDynamic) {
        ekf_.updateGyro(o.gyro_rad_s);
        ekf_.predict(o.wheel_speed_mps, steer_rad_, 0.0);
      } else {
        ekf_.predict(o, 0.0);
      }
      last_odo_ = t_s;
      next_odo_ = t_s + odo_dt_;
      started_ = true;
    }
    if (t_s >= next_gnss_ - kTimeEps) {
      const GnssFix fix = sensors_.gnss(truth);
      if (!ekf_.initialised()) {
        const bool gnss_heading = std::isfinite(fix.heading_rad);
        ekf_.initialise(fix.x_m, fix.y_m, gnss_heading ? fix.heading_rad : map_heading_rad,
                        gnss_heading ? spec_.gnss_heading_std_rad : spec_.map_heading_std_rad);
      } else {
        ekf_.updatePosition(fix.x_m, fix.y_m);
        if (spec_.gnss_heading_std_rad > 0.0) ekf_.updateHeading(fix.heading_rad);
      }
      while (next_gnss_ <= t_s + kTimeEps) next_gnss_ += gnss_dt_;
    }
    // Before the first usable fix the controller sees the truth (never happens with finite
    // fixes: the first comes at t = 0).
    if (!ekf_.initialised()) return truth;
    // v_x: the mean of the wheel speeds of the last control period (the IMU decimated to the
    // control rate: its white noise divided by the square root of their number, at the price of
    // half a period's delay) times the filter's gain. The kinematic filter's r is the mean gyro
    // less its bias and v_y = l_r r; the dynamic filter's v_y and r are its own states.
    State z = ekf_.vehicleState();
    if (n_odo_ > 0) {
      const auto& x = ekf_.mean();
      z[kVx] = x[Filter::kEgain] * sum_w_ / n_odo_;
      if constexpr (!kDynamic) {
        z[kYawRate] = sum_g_ / n_odo_ - x[Filter::kEbias];
        z[kVy] = lr_m_ * z[kYawRate];
      }
    }
    sum_w_ = sum_g_ = 0.0;
    n_odo_ = 0;
    return z;
  }

  void fill(EstimationMetrics& m) const noexcept {
    m.gnss_position = ekf_.positionStats();
    m.gnss_heading = ekf_.headingStats();
    if constexpr (kDynamic) m.gyro = ekf_.gyroStats();
    m.odometry_skipped = ekf_.skippedOdometry();
    m.gyro_bias_true_rad_s = sensors_.gyroBias();
    m.gyro_bias_estimate_rad_s = ekf_.mean()[Filter::kEbias];
    m.gyro_bias_std_rad_s = std::sqrt(ekf_.covariance()(Filter::kEbias, Filter::kEbias));
    m.wheel_gain_true = 1.0 / (1.0 + spec_.wheel_speed_scale_error);
    m.wheel_gain_estimate = ekf_.mean()[Filter::kEgain];
  }

 private:
  static constexpr double kTimeEps = 1e-9;  // [s]

  void odometry(const OdometrySample& o, double dt_s) noexcept {
    if constexpr (kDynamic) {
      ekf_.predict(o.wheel_speed_mps, steer_rad_, dt_s);
      ekf_.updateGyro(o.gyro_rad_s);
    } else {
      ekf_.predict(o, dt_s);
    }
    if (std::isfinite(o.wheel_speed_mps) && std::isfinite(o.gyro_rad_s)) {
      sum_w_ += o.wheel_speed_mps;
      sum_g_ += o.gyro_rad_s;
      ++n_odo_;
    }
  }

  // The filter is told the sensors' data-sheet noise, never the simulated bias or scale error.
  static EkfSettings settings(const vehicle::VehicleParams& params, const RunSpec& spec) {
    EkfSettings e;
    e.gnss_position_std_m = std::max(spec.position_noise_std_m, 1e-3);
    e.gnss_heading_std_rad = spec.sensors.gnss_heading_std_rad;
    e.wheel_speed_std_mps = spec.sensors.wheel_speed_std_mps;
    e.gyro_std_rad_s = spec.sensors.gyro_std_rad_s;
    e.gyro_bias_walk_rad_s_sqrt_s = spec.sensors.gyro_bias_walk_rad_s_sqrt_s;
    e.model_position_std_m_sqrt_s = spec.sensors.model_position_std_m_sqrt_s;
    e.lr_m = params.chassis.lr_m;
    return e;
  }
  // The dynamic filter's model is the controller's: its prediction parameters (the plant's
  // matched stiffness unless table 5.1 is asked for) and options.
  static Filter make(const vehicle::VehicleParams& params, const RunSpec& spec) {
    if constexpr (kDynamic) {
      DynamicEkfSettings d;
      d.base = settings(params, spec);
      d.lateral_speed_std_mps_sqrt_s = spec.sensors.model_lateral_speed_std_mps_sqrt_s;
      d.yaw_rate_std_rad_s_sqrt_s = spec.sensors.model_yaw_rate_std_rad_s_sqrt_s;
      const vehicle::BicycleModel model(predictionParams(params, spec.plant, spec.prediction_tyres),
                                        spec.controller.model);
      return DynamicEkf(model, d);
    } else {
      return Ekf(settings(params, spec));
    }
  }
  SensorSpec spec_;
  SimulatedSensors sensors_;
  Filter ekf_;
  double odo_dt_, gnss_dt_;
  double lr_m_;
  bool started_ = false;
  double steer_rad_ = 0.0;
  double last_odo_ = 0.0, next_odo_ = 0.0, next_gnss_ = 0.0;
  double sum_w_ = 0.0, sum_g_ = 0.0;  // odometry since the last control instant
  int n_odo_ = 0;
};

// The state the controller saw against the truth, summed over the control instants.
struct EstimationErrors {
  double pos2 = 0.0, cross2 = 0.0, psi2 = 0.0, v2 = 0.0, r2 = 0.0;
  int n = 0;
  void add(const State& seen, const State& truth) noexcept {
    const double ex = seen[kX] - truth[kX], ey = seen[kY] - truth[kY];
    const double cross = -std::sin(truth[kPsi]) * ex + std::cos(truth[kPsi]) * ey;
    const double epsi = wrapAngle(seen[kPsi] - truth[kPsi]);
    pos2 += ex * ex + ey * ey;
    cross2 += cross * cross;
    psi2 += epsi * epsi;
    v2 += (seen[kVx] - truth[kVx]) * (seen[kVx] - truth[kVx]);
    r2 += (seen[kYawRate] - truth[kYawRate]) * (seen[kYawRate] - truth[kYawRate]);
    ++n;
  }
  void fill(EstimationMetrics& m) const noexcept {
    if (n == 0) return;
    m.position_rms_m = std::sqrt(pos2 / n);
    m.cross_track_rms_m = std::sqrt(cross2 / n);
    m.heading_rms_rad = std::sqrt(psi2 / n);
    m.speed_rms_mps = std::sqrt(v2 / n);
    m.yaw_rate_rms_rad_s = std::sqrt(r2 / n);
  }
};

// A command this far below the reference's acceleration while a vehicle is constrained counts
// as being held back by it [m/s^2].
constexpr double kHeldBackAccelMarginMps2 = 0.1;

}  // namespace

State initialState(const reference::Trajectory& ref, const RunSpec& spec) noexcept {
  if (ref.z.empty()) return State::Zero();
  State z0 = ref.z[0];
  z0[kX] -= spec.initial_lateral_offset_m * std::sin(z0[kPsi]);
  z0[kY] += spec.initial_lateral_offset_m * std::cos(z0[kPsi]);
  z0[kPsi] += spec.initial_heading_error_rad;
  return z0;
}

std::string initialStateProblem(const State& z0, const vehicle::VehicleParams& params,
                                double steer_max_rad) {
  std::ostringstream os;
  if (!z0.allFinite()) return "a value is not finite";
  const double vx = z0[kVx], vy = z0[kVy], r = z0[kYawRate];
  const double vy_max = std::max(0.5, std::tan(15.0 * kPi / 180.0) * vx);
  const double r_max = 1.5 * vx * std::tan(steer_max_rad) / params.chassis.wheelbase() + 0.05;
  if (!(vx >= 0.0 && vx <= 60.0)) {
    os << "v_x = " << vx << " m/s; allowed: [0, 60] m/s";
  } else if (std::abs(vy) > vy_max) {
    os << "v_y = " << vy << " m/s; allowed: |v_y| <= " << vy_max
       << " m/s (max(0.5 m/s, tan(15 deg) v_x))";
  } else if (std::abs(r) > r_max) {
    os << "yaw rate = " << r << " rad/s; allowed: |r| <= " << r_max
       << " rad/s (1.5 v_x tan(delta_max) / L + 0.05)";
  }
  return os.str();
}

RunResult run(const vehicle::VehicleParams& params, const reference::Trajectory& ref,
              const RunSpec& spec, const QpObserver& observer) {
  const int steps = checkedSteps(spec, ref);
  const auto& cs = spec.controller;
  const double dt = cs.dt_s;
  const int H = cs.horizon;
  RunResult out;
  out.spec = spec;
  out.trace.reserve(steps);

  vehicle::VehicleParams prediction = predictionParams(params, spec.plant, spec.prediction_tyres);
  // The scenario's actuator rate replaces the vehicle file's in the four-wheel plant (plants.cpp).
  if (spec.plant == PlantKind::kFourWheel && spec.steering_actuator_rate_rad_s > 0.0) {
    prediction.steering.rate_limit_rad_s = spec.steering_actuator_rate_rad_s;
  }
  mpc::MpcController controller(prediction, cs);
  const std::unique_ptr<detail::Plant> plant = detail::makePlant(params, spec);
  plant->reset(initialState(ref, spec));

  std::mt19937_64 rng(spec.seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  detail::OdometryKalman estimator(spec.position_noise_std_m, spec.odometry_std_mps, dt);
  const bool noisy = spec.position_noise_std_m > 0.0;
  const bool use_ekf = noisy && spec.estimator == EstimatorKind::kEkf;
  const bool use_dynamic = noisy && spec.estimator == EstimatorKind::kEkfDynamic;
  EkfStage<Ekf> ekf(params, spec);
  EkfStage<DynamicEkf> dynamic(params, spec);
  const int nveh = static_cast<int>(spec.vehicles.size());
  std::vector<mpc::OtherVehicle> others(nveh);
  std::vector<std::vector<Eigen::Vector2d>> predicted(nveh, std::vector<Eigen::Vector2d>(H + 1));
  std::vector<std::vector<double>> predicted_s(nveh, std::vector<double>(H + 1));
  std::vector<State> window_z(H + 1);  // the re-planned reference once anchored
  std::vector<Input> window_u(H + 1);
  const double own_half_width = 0.5 * params.chassis.width_m;

  // The other vehicles' scripts for this run: stop-and-go expanded once (no allocation per
  // step), cut-ins resolved when they trigger.
  std::vector<ScriptedVehicle> traffic = spec.vehicles;
  for (auto& v : traffic) {
    v.speed_changes = expandedSpeedChanges(v);
    v.stop_and_go.clear();
  }
  const detail::TruckBody body = detail::truckBody(params.chassis);
  const double own_front_m = cs.gap_between_bumpers ? params.chassis.frontBumperM() : 0.0;
  detail::SafetyMonitor monitor(body, own_half_width + cs.lateral_clearance_m, traffic);
  monitor.observe(0.0, plant->state());
  // The replay's recordings, sized once: the loop only writes into them.
  if (spec.record_replay) {
    out.predicted_xy.assign(static_cast<std::size_t>(steps) * (H + 1), Eigen::Vector2d::Zero());
    out.vehicle_poses.assign(static_cast<std::size_t>(steps) * nveh, VehiclePose{});
  }

  Input u_prev = ref.u[0];
  double max_lat = 0.0, max_long = 0.0;
  int emergency_steps = 0;
  const auto wall0 = std::chrono::steady_clock::now();
  int kr = 0;  // reference clock: k, unless re-timed behind a preceding vehicle
  // Once a vehicle has held us back, the reference is re-anchored to our position for the rest
  // of the run (issue 10 item 4); before that, the thesis' timing (k) is kept exactly.
  bool anchored = false;
  EstimationErrors errors;
  double period_start = 0.0;
  // Every plant step: the safety monitor, and the EKF's odometry at its own rate.
  const detail::PlantStepObserver observe = [&](double elapsed) {
    if (use_ekf) ekf.afterPlantStep(period_start + elapsed, plant->state());
    if (use_dynamic) dynamic.afterPlantStep(period_start + elapsed, plant->state());
    return monitor.observe(period_start + elapsed, plant->state());
  };
  for (int k = 0; k < steps && !monitor.collided(); ++k, ++kr) {
    const double t = k * dt;
    const State z = plant->state();
    // What the controller sees.
    State z_meas = z;
    if (use_ekf) {
      z_meas = ekf.atControlInstant(t, z, ref.z[std::min(kr, ref.size() - 1)][kPsi]);
    } else if (use_dynamic) {
      z_meas = dynamic.atControlInstant(t, z, ref.z[std::min(kr, ref.size() - 1)][kPsi]);
    } else if (noisy) {
      z_meas[kX] += spec.position_noise_std_m * noise(rng);
      z_meas[kY] += spec.position_noise_std_m * noise(rng);
      if (spec.estimator == EstimatorKind::kOdometryKalman) {
        estimator.update(z, z_meas, rng, noise);
      }
    }
    if (noisy) errors.add(z_meas, z);
    triggerCutIns(traffic, t, z, body, ref.s_m[std::min(kr, ref.size() - 1)]);
    updateVehicles(spec, traffic, t, others, predicted);
    // Re-timing uses what the controller sees, not the truth.
    if (spec.retime_behind_vehicle && anchored) kr = anchoredSample(ref, z_meas, kr, k);
    mpc::MpcInput in;
    if (spec.retime_behind_vehicle && anchored && spec.replan_reference) {
      // Re-planned from where we are: the profile's speed at most, from our own speed up at
      // a_max; the yaw rate and steering of that speed (issue 10 item 4).
      const State& zk = ref.z[kr];
      const double s_here = ref.s_m[kr] + std::cos(zk[kPsi]) * (z_meas[kX] - zk[kX]) +
                            std::sin(zk[kPsi]) * (z_meas[kY] - zk[kY]);
      reference::replannedWindow(ref, s_here, z_meas[kVx], cs.accel_max_mps2, window_z, window_u);
      in.z_ref = window_z;
      in.u_ref = window_u;
      pathCoordinates(spec, traffic, t, window_z[0], s_here, others, predicted_s);
    } else {
      in.z_ref = std::span<const State>(ref.z).subspan(kr, H + 1);
      in.u_ref = std::span<const Input>(ref.u).subspan(kr, H + 1);
      pathCoordinates(spec, traffic, t, ref.z[kr], ref.s_m[kr], others, predicted_s);
    }
    in.z0 = z_meas;
    in.u_prev = u_prev;
    in.vehicles = others;
    in.lateral_velocity_estimated = !use_ekf;  // the kinematic EKF's v_y is l_r r
    const auto& r = controller.step(in);
    if (nveh > 0 && (r.distance_constraint_binding || r.fallback ||
                     (r.distance_constraint_active &&
                      r.u[kAccel] < ref.u[kr][kAccel] - kHeldBackAccelMarginMps2))) {
      anchored = true;
    }
    if (r.u[kAccel] < cs.accel_min_mps2 - 1e-6) ++emergency_steps;
    if (observer) observer(k, controller.lastQp());

    TraceRow row = traceRow(t, z, ref, kr, r, *plant);
    measureGap(z, others, cs, own_half_width, own_front_m, row);
    out.trace.push_back(row);
    if (spec.record_replay) recordReplay(k, r, others, out);

    period_start = t;
    dynamic.setSteering(r.u[kSteer]);
    plant->advance(r.u, dt, max_lat, max_long, observe);
    u_prev = r.u;
  }
  if (monitor.collided()) out.end = RunEnd::kCollision;
  if (spec.record_replay) {  // a run cut short by a collision: only its steps
    out.predicted_xy.resize(out.trace.size() * (H + 1));
    out.vehicle_poses.resize(out.trace.size() * nveh);
  }
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  out.metrics = computeMetrics(out.trace, dt, spec.map_centre.get(), spec.map_undrivable_s_m);
  out.metrics.max_lateral_accel_mps2 = max_lat;
  out.metrics.max_abs_long_accel_mps2 = max_long;
  plant->rollExtremes(out.metrics);
  monitor.fill(out.metrics);
  out.metrics.emergency_braking_s = emergency_steps * dt;
  if (noisy) errors.fill(out.metrics.estimation);
  if (use_ekf) ekf.fill(out.metrics.estimation);
  if (use_dynamic) dynamic.fill(out.metrics.estimation);
  out.metrics.sim_wall_time_s = wall;
  out.metrics.real_time_factor =
      wall > 0.0 ? static_cast<double>(out.trace.size()) * dt / wall : 0.0;
  return out;
}

}  // namespace truckmpc::sim
