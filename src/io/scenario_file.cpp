// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#include "truckmpc/io/scenario_file.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>
#include <new>
#include <set>
#include <stdexcept>

#include "common/detail/file_io.hpp"
#include "common/detail/yaml_reader.hpp"
#include "io/detail/traffic_randomization.hpp"
#include "truckmpc/common/data_path.hpp"
#include "truckmpc/reference/lane_fit.hpp"
#include "truckmpc/reference/opendrive.hpp"
#include "truckmpc/reference/road.hpp"
#include "truckmpc/reference/scenarios.hpp"
#include "truckmpc/reference/speed_profile.hpp"
#include "truckmpc/vehicle/vehicle_file.hpp"

namespace truckmpc::io {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

using truckmpc::detail::YamlMap;
constexpr double kDeg = kPi / 180.0;

// A variant's keys replace the base's; nested mappings merge key by key.
YAML::Node merge(const YAML::Node& base, const YAML::Node& over) {
  if (!base.IsMap() || !over.IsMap()) return YAML::Clone(over);
  YAML::Node out = YAML::Clone(base);
  for (auto it = over.begin(); it != over.end(); ++it) {
    const std::string key = it->first.Scalar();  // keys are plain strings (loadYamlFile)
    out[key] = out[key] ? merge(out[key], it->second) : YAML::Clone(it->second);
  }
  return out;
}

// Resolves a file named in a scenario: relative to the scenario file, then to the shipped data.
std::string resolveFile(const std::string& name, const std::string& scenario_path) {
  namespace fs = std::filesystem;
  const fs::path p(name);
  if (p.is_absolute()) return name;
  const fs::path near = fs::path(scenario_path).parent_path() / p;
  if (fs::exists(near)) return near.string();
  return dataPath(name);
}

reference::Side side(YamlMap& m) {
  return m.choice("side", {"left", "right"}, "left") == "left" ? reference::Side::kLeft
                                                               : reference::Side::kRight;
}

template <int N>
Eigen::Matrix<double, N, 1> vec(YamlMap& m, const std::string& key,
                                const Eigen::Matrix<double, N, 1>& fallback, double lo, double hi) {
  auto v = m.optionalNumbers(key, lo, hi, N);
  if (!v) return fallback;
  Eigen::Matrix<double, N, 1> out;
  for (int i = 0; i < N; ++i) out[i] = (*v)[i];
  return out;
}

vehicle::HeadingMode headingMode(YamlMap& m, const std::string& key,
                                 vehicle::HeadingMode fallback) {
  const std::string def =
      fallback == vehicle::HeadingMode::kKinematic ? "kinematic" : "yaw_rate_state";
  return m.choice(key, {"yaw_rate_state", "kinematic"}, def) == "kinematic"
             ? vehicle::HeadingMode::kKinematic
             : vehicle::HeadingMode::kYawRateState;
}

vehicle::Integrator integrator(YamlMap& m, const std::string& key, vehicle::Integrator fallback) {
  const std::string def = fallback == vehicle::Integrator::kRk4 ? "rk4" : "euler";
  return m.choice(key, {"euler", "rk4"}, def) == "rk4" ? vehicle::Integrator::kRk4
                                                       : vehicle::Integrator::kEuler;
}

void readController(YamlMap& c, mpc::MpcSettings& s) {
  s.horizon = static_cast<int>(c.integer("horizon", 0, 100000, s.horizon));
  s.dt_s = c.number("dt_s", -kInf, kInf, s.dt_s);
  s.q_diag = vec<6>(c, "q_diag", s.q_diag, -kInf, kInf);
  s.qf_diag = vec<6>(c, "qf_diag", s.qf_diag, -kInf, kInf);
  s.r_diag = vec<2>(c, "r_diag", s.r_diag, -kInf, kInf);
  s.rate_weight_diag = vec<2>(c, "rate_weight_diag", s.rate_weight_diag, -kInf, kInf);
  s.accel_min_mps2 = c.number("accel_min_mps2", -kInf, kInf, s.accel_min_mps2);
  s.accel_max_mps2 = c.number("accel_max_mps2", -kInf, kInf, s.accel_max_mps2);
  s.steer_max_rad = c.number("steer_max_rad", -kInf, kInf, s.steer_max_rad);
  s.jerk_max_mps3 = c.number("jerk_max_mps3", -kInf, kInf, s.jerk_max_mps3);
  s.steer_rate_max_rad_s = c.number("steer_rate_max_rad_s", -kInf, kInf, s.steer_rate_max_rad_s);
  s.state_error_max = vec<6>(c, "state_error_max", s.state_error_max, -kInf, kInf);
  s.soft_state_bounds = c.boolean("soft_state_bounds", s.soft_state_bounds);
  s.soft_bound_course = c.boolean("soft_bound_course", s.soft_bound_course);
  s.slack_weight_linear = c.number("slack_weight_linear", -kInf, kInf, s.slack_weight_linear);
  s.slack_weight_quadratic =
      c.number("slack_weight_quadratic", -kInf, kInf, s.slack_weight_quadratic);
  s.lateral_accel_limit = c.boolean("lateral_accel_limit", s.lateral_accel_limit);
  s.lateral_accel_transient = c.boolean("lateral_accel_transient", s.lateral_accel_transient);
  s.lateral_accel_transient_from_mps =
      c.number("lateral_accel_transient_from_mps", -kInf, kInf, s.lateral_accel_transient_from_mps);
  s.lateral_accel_transient_full_mps =
      c.number("lateral_accel_transient_full_mps", -kInf, kInf, s.lateral_accel_transient_full_mps);
  s.lateral_accel_steering_step =
      c.boolean("lateral_accel_steering_step", s.lateral_accel_steering_step);
  s.lateral_accel_max_mps2 =
      c.number("lateral_accel_max_mps2", -kInf, kInf, s.lateral_accel_max_mps2);
  s.min_distance_m = c.number("min_distance_m", -kInf, kInf, s.min_distance_m);
  s.headway_s = c.number("headway_s", -kInf, kInf, s.headway_s);
  s.standstill_distance_m = c.number("standstill_distance_m", -kInf, kInf, s.standstill_distance_m);
  s.lateral_clearance_m = c.number("lateral_clearance_m", -kInf, kInf, s.lateral_clearance_m);
  s.distance_margin_m = c.number("distance_margin_m", -kInf, kInf, s.distance_margin_m);
  s.terminal_closing_time_s =
      c.number("terminal_closing_time_s", -kInf, kInf, s.terminal_closing_time_s);
  s.emergency_decel_mps2 = c.number("emergency_decel_mps2", -kInf, kInf, s.emergency_decel_mps2);
  s.gap_between_bumpers = c.boolean("gap_between_bumpers", s.gap_between_bumpers);
  s.gap_reference = c.boolean("gap_reference", s.gap_reference);
  s.riccati_terminal_cost = c.boolean("riccati_terminal_cost", s.riccati_terminal_cost);
  s.follow_extra_gap_m = c.number("follow_extra_gap_m", -kInf, kInf, s.follow_extra_gap_m);
  s.follow_extra_headway_s =
      c.number("follow_extra_headway_s", -kInf, kInf, s.follow_extra_headway_s);
  s.follow_time_constant_s =
      c.number("follow_time_constant_s", -kInf, kInf, s.follow_time_constant_s);
  s.emergency_braking = c.boolean("emergency_braking", s.emergency_braking);
  s.lead_brake_decel_mps2 = c.number("lead_brake_decel_mps2", -kInf, kInf, s.lead_brake_decel_mps2);
  s.collision_gap_m = c.number("collision_gap_m", -kInf, kInf, s.collision_gap_m);
  s.safety_weight = c.number("safety_weight", -kInf, kInf, s.safety_weight);
  s.safe_distance_weight = c.number("safe_distance_weight", -kInf, kInf, s.safe_distance_weight);
  s.comfort_decel_weight = c.number("comfort_decel_weight", -kInf, kInf, s.comfort_decel_weight);
  s.standstill_speed_mps = c.number("standstill_speed_mps", -kInf, kInf, s.standstill_speed_mps);
  s.drive_off_speed_mps = c.number("drive_off_speed_mps", -kInf, kInf, s.drive_off_speed_mps);
  s.standstill_hold_decel_mps2 =
      c.number("standstill_hold_decel_mps2", -kInf, kInf, s.standstill_hold_decel_mps2);
  s.affine_residual = c.boolean("affine_residual", s.affine_residual);
  s.prediction_substeps =
      static_cast<int>(c.integer("prediction_substeps", 0, 100000, s.prediction_substeps));
  s.warm_start = c.boolean("warm_start", s.warm_start);
  s.warm_start_shift = c.boolean("warm_start_shift", s.warm_start_shift);
  s.model.heading = headingMode(c, "heading", s.model.heading);
  s.model.integrator = integrator(c, "integrator", s.model.integrator);
  c.finish();
  // The allowed values are MpcSettings::validate's (one definition).
  try {
    s.validate(c.path() + ".");
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(c.file() + ": " + e.what());
  }
}

// One entry of a vehicle's `events` list (docs/scenarios.md).
void readEvent(YamlMap& e, sim::ScriptedVehicle& out) {
  const std::string type =
      e.choice("type", {"brake", "accelerate", "stop_and_go", "cut_in", "cut_out"}, "brake");
  if (type == "brake" || type == "accelerate") {
    sim::SpeedChange sc;
    sc.t_s = e.number("t_s", 0.0, 3600.0);
    sc.speed_mps =
        type == "brake" ? e.number("speed_mps", 0.0, 60.0, 0.0) : e.number("speed_mps", 0.0, 60.0);
    sc.accel_mps2 =
        type == "brake" ? e.number("decel_mps2", 0.01, 10.0) : e.number("accel_mps2", 0.01, 10.0);
    out.speed_changes.push_back(sc);
  } else if (type == "stop_and_go") {
    sim::StopAndGo g;
    g.t_s = e.number("t_s", 0.0, 3600.0);
    g.cycles = static_cast<int>(e.integer("cycles", 1, 1000, g.cycles));
    g.decel_mps2 = e.number("decel_mps2", 0.01, 10.0, g.decel_mps2);
    g.stop_s = e.number("stop_s", 0.0, 3600.0, g.stop_s);
    g.accel_mps2 = e.number("accel_mps2", 0.01, 10.0, g.accel_mps2);
    g.speed_mps = e.number("speed_mps", 0.0, 60.0, out.speed_mps);
    g.cruise_s = e.number("cruise_s", 0.0, 3600.0, g.cruise_s);
    out.stop_and_go.push_back(g);
  } else if (type == "cut_in") {
    if (out.cut_in) e.fail("type", "= 'cut_in' is given twice; allowed: one cut-in per vehicle");
    sim::CutIn c;
    c.t_s = e.number("t_s", 0.0, 3600.0);
    c.gap_m = e.number("gap_m", 0.0, 1000.0);
    c.relative_speed_mps = e.number("relative_speed_mps", -60.0, 60.0, c.relative_speed_mps);
    c.duration_s = e.number("duration_s", 0.1, 60.0, c.duration_s);
    c.lane_offset_m = e.number("lane_offset_m", -20.0, 20.0, c.lane_offset_m);
    out.cut_in = c;
  } else {
    sim::LaneShift ls;
    ls.t_s = e.number("t_s", 0.0, 3600.0);
    ls.offset_m = e.number("offset_m", -20.0, 20.0);
    ls.duration_s = e.number("duration_s", 0.1, 60.0, ls.duration_s);
    out.lane_shifts.push_back(ls);
  }
  e.finish();
}

// A vehicle: on a straight line (`along: line`, the thesis' x_m, y_m, heading_deg) or on the
// road (`along: road`, at s_m and lane_offset_m; the road is set once it is built).
sim::ScriptedVehicle readVehicle(YamlMap& v, int index, bool& on_road) {
  sim::ScriptedVehicle out;
  out.name = v.string("name", "vehicle" + std::to_string(index));
  on_road = v.choice("along", {"line", "road"}, "line") == "road";
  if (on_road) {
    out.s_m = v.number("s_m", -1e5, 1e5);
    out.lane_offset_m = v.number("lane_offset_m", -20.0, 20.0, 0.0);
  } else {
    out.x_m = v.number("x_m", -1e6, 1e6);
    out.y_m = v.number("y_m", -1e6, 1e6);
    out.heading_rad = v.number("heading_deg", -360.0, 360.0, 0.0) * kDeg;
  }
  out.speed_mps = v.number("speed_mps", 0.0, 60.0);
  out.width_m = v.number("width_m", 0.5, 4.0, out.width_m);
  out.length_m = v.number("length_m", 0.0, 30.0, out.length_m);
  for (auto& c : v.maps("speed_changes")) {
    sim::SpeedChange sc;
    sc.t_s = c.number("t_s", 0.0, 3600.0);
    sc.speed_mps = c.number("speed_mps", 0.0, 60.0);
    sc.accel_mps2 = c.number("accel_mps2", 0.01, 10.0, sc.accel_mps2);
    c.finish();
    out.speed_changes.push_back(sc);
  }
  for (auto& c : v.maps("lane_changes")) {
    sim::LaneShift ls;
    ls.t_s = c.number("t_s", 0.0, 3600.0);
    ls.offset_m = c.number("offset_m", -20.0, 20.0);
    ls.duration_s = c.number("duration_s", 0.1, 60.0, ls.duration_s);
    c.finish();
    out.lane_shifts.push_back(ls);
  }
  for (auto& e : v.maps("events")) readEvent(e, out);
  // Scripts run in time order (a later entry of the list may start earlier).
  std::stable_sort(
      out.speed_changes.begin(), out.speed_changes.end(),
      [](const sim::SpeedChange& a, const sim::SpeedChange& b) { return a.t_s < b.t_s; });
  v.finish();
  return out;
}

// Time to drive the path from s0 to its end (or to the profile's stop) with the profile [s].
double traverseTime(const reference::Path& path, const reference::SpeedProfile& profile,
                    double s0) {
  if (profile.hasStandstill()) {  // timed as the reference is (SpeedProfile::advance)
    const double dt = 0.05;
    double t = 0.0, s = s0;
    while (s < path.length() - 1e-6 && t < 3600.0) {
      const double next = profile.advance(s, dt);
      if (!(next > s)) break;  // stopped
      s = next;
      t += dt;
    }
    return t;
  }
  const double ds = 0.5;
  double t = 0.0;
  for (double s = s0; s < path.length(); s += ds) {
    t += std::min(ds, path.length() - s) / std::max(0.1, profile.speed(s + 0.5 * ds));
  }
  return t;
}

// The plants of the file (`plants`, default four_wheel), replaced by the command line's.
std::vector<sim::PlantKind> readPlants(YamlMap& root, const YAML::Node& node,
                                       const ScenarioOverrides& ov) {
  std::vector<sim::PlantKind> plants;
  if (root.has("plants")) {
    YAML::Node p = node["plants"];
    if (!p.IsSequence() || p.size() == 0)
      root.fail("plants", "must be a non-empty list of bicycle / four_wheel");
    for (std::size_t i = 0; i < p.size(); ++i) {
      const std::string v = p[i].IsScalar() ? p[i].Scalar() : "";
      if (v == "bicycle") {
        plants.push_back(sim::PlantKind::kBicycle);
      } else if (v == "four_wheel") {
        plants.push_back(sim::PlantKind::kFourWheel);
      } else {
        root.fail("plants[" + std::to_string(i) + "]",
                  "= '" + v + "' is not allowed; allowed: bicycle, four_wheel");
      }
    }
  }
  root.touch("plants");
  if (plants.empty()) plants.push_back(sim::PlantKind::kFourWheel);
  if (!ov.plants.empty()) plants = ov.plants;

  return plants;
}

// Where and how fast the run starts (`initial`), as far as the reference depends on it.
struct InitialStart {
  bool has_speed = false;
  double speed_mps = 0.0;  ///< initial.speed_mps: the reference starts at this speed [m/s]
  double s_m = 0.0;        ///< initial.s_m: the arc length the run starts at [m]
};

// Rewrites a library validation message "<Spec>: 'member' = value ..." into "<file>: field
// '<section>.<key>' = value ..." with the scenario's own key for the member (names: member ->
// key); a message without a known member keeps its text after the file and section.
[[noreturn]] void rethrowAsField(const std::invalid_argument& e, const std::string& file,
                                 const std::string& section,
                                 const std::vector<std::pair<std::string, std::string>>& names) {
  const std::string what = e.what();
  for (const auto& [member, key] : names) {
    const std::string quoted = "'" + member + "'";
    const std::size_t at = what.find(quoted);
    if (at == std::string::npos) continue;
    throw std::invalid_argument(file + ": field '" + section + "." + key + "'" +
                                what.substr(at + quoted.size()));
  }
  throw std::invalid_argument(file + ": field '" + section + "': " + what);
}

// The run settings outside the controller: plant, start, noise, re-timing, other vehicles.
void readRunSettings(YamlMap& root, sim::RunSpec& spec, std::vector<bool>& on_road,
                     InitialStart& start) {
  if (auto p = root.optionalMap("plant")) {
    spec.bicycle_dt_s = p->number("bicycle_dt_s", 1e-4, 1.0, spec.bicycle_dt_s);
    spec.bicycle_integrator = integrator(*p, "bicycle_integrator", spec.bicycle_integrator);
    spec.plant_heading = headingMode(*p, "heading", spec.plant_heading);
    spec.cruise_lookahead_s = p->number("cruise_lookahead_s", 0.01, 5.0, spec.cruise_lookahead_s);
    spec.steering_actuator_rate_rad_s = p->number("steering_actuator_rate_rad_s", 0.0, 100.0, 0.0);
    spec.longitudinal = p->choice("longitudinal", {"acceleration_feedforward", "cruise_lookahead"},
                                  "acceleration_feedforward") == "cruise_lookahead"
                            ? sim::LongitudinalInterface::kCruiseLookahead
                            : sim::LongitudinalInterface::kAccelerationFeedforward;
    spec.prediction_tyres =
        p->choice("prediction_tyres", {"matched", "table_5_1"}, "matched") == "table_5_1"
            ? sim::PredictionTyres::kTable51
            : sim::PredictionTyres::kMatched;
    p->finish();
  }
  if (auto i = root.optionalMap("initial")) {
    spec.initial_lateral_offset_m = i->number("lateral_offset_m", -20.0, 20.0, 0.0);
    spec.initial_heading_error_rad = i->number("heading_error_deg", -90.0, 90.0, 0.0) * kDeg;
    start.has_speed = i->has("speed_mps");
    start.speed_mps = i->number("speed_mps", 0.0, 60.0, 0.0);
    start.s_m = i->number("s_m", 0.0, 1e6, 0.0);
    i->finish();
  }
  // The estimator: noise.estimator (the thesis' block) or sensors.estimator, not both.
  const std::vector<std::string> estimators = {"ekf", "ekf_dynamic", "kalman", "odometry_kalman",
                                               "none"};
  auto estimatorKind = [](const std::string& e) {
    if (e == "none") return sim::EstimatorKind::kNone;
    if (e == "ekf_dynamic") return sim::EstimatorKind::kEkfDynamic;
    return e == "ekf" ? sim::EstimatorKind::kEkf : sim::EstimatorKind::kOdometryKalman;
  };
  bool estimator_given = false;
  if (auto n = root.optionalMap("noise")) {
    spec.position_noise_std_m = n->number("position_std_m", 0.0, 10.0, 0.0);
    if (n->has("estimator")) {
      spec.estimator = estimatorKind(n->choice("estimator", estimators, "ekf"));
      estimator_given = true;
    }
    spec.odometry_std_mps = n->number("odometry_std_mps", 0.0, 5.0, spec.odometry_std_mps);
    n->finish();
  }
  if (auto n = root.optionalMap("sensors")) {
    if (n->has("estimator")) {
      if (estimator_given) {
        n->fail("estimator", "is given twice (also noise.estimator); allowed: one of the two");
      }
      spec.estimator = estimatorKind(n->choice("estimator", estimators, "ekf"));
    }
    auto& se = spec.sensors;
    se.gnss_rate_hz = n->number("gnss_rate_hz", 0.1, 1000.0, se.gnss_rate_hz);
    se.gnss_heading_std_rad = n->number("gnss_heading_std_rad", 0.0, 1.0, se.gnss_heading_std_rad);
    se.imu_rate_hz = n->number("imu_rate_hz", 1.0, 1000.0, se.imu_rate_hz);
    se.wheel_speed_std_mps = n->number("wheel_speed_std_mps", 0.0, 5.0, se.wheel_speed_std_mps);
    se.wheel_speed_scale_error =
        n->number("wheel_speed_scale_error", -0.2, 0.2, se.wheel_speed_scale_error);
    se.gyro_std_rad_s = n->number("gyro_std_rad_s", 0.0, 1.0, se.gyro_std_rad_s);
    se.gyro_bias_rad_s = n->number("gyro_bias_rad_s", -0.2, 0.2, se.gyro_bias_rad_s);
    se.gyro_bias_walk_rad_s_sqrt_s =
        n->number("gyro_bias_walk_rad_s_sqrt_s", 0.0, 0.1, se.gyro_bias_walk_rad_s_sqrt_s);
    se.map_heading_std_rad = n->number("map_heading_std_rad", 1e-6, 1.0, se.map_heading_std_rad);
    se.model_position_std_m_sqrt_s =
        n->number("model_position_std_m_sqrt_s", 0.0, 10.0, se.model_position_std_m_sqrt_s);
    se.model_lateral_speed_std_mps_sqrt_s = n->number("model_lateral_speed_std_mps_sqrt_s", 0.0,
                                                      100.0, se.model_lateral_speed_std_mps_sqrt_s);
    se.model_yaw_rate_std_rad_s_sqrt_s =
        n->number("model_yaw_rate_std_rad_s_sqrt_s", 0.0, 10.0, se.model_yaw_rate_std_rad_s_sqrt_s);
    n->finish();
  }
  spec.retime_behind_vehicle = root.boolean("retime_behind_vehicle", spec.retime_behind_vehicle);
  spec.replan_reference = root.boolean("replan_reference", spec.replan_reference);
  spec.retime_threshold_m = root.number("retime_threshold_m", 0.0, 100.0, spec.retime_threshold_m);
  spec.vehicles_prediction_scripted =
      root.choice("vehicle_prediction", {"constant_velocity", "scripted"}, "constant_velocity") ==
      "scripted";
  {
    int k = 0;
    for (auto& v : root.maps("vehicles")) {
      bool road = false;
      spec.vehicles.push_back(readVehicle(v, k++, road));
      on_road.push_back(road);
    }
  }
}

// An OpenDRIVE lane's centre line as raw road points (the input of a CSV road): `file`, `route`
// (a list of road ids) or `road` (one id), `lane`, `ds_m`.
reference::RoadCsv readOpenDriveLane(YamlMap& road, const YAML::Node& node, const std::string& file,
                                     std::string& note, std::vector<Eigen::Vector2d>& left,
                                     std::vector<Eigen::Vector2d>& right) {
  const std::string xodr = resolveFile(road.string("file"), file);
  std::vector<std::string> route;
  if (road.has("route") == road.has("road")) {
    road.fail("route", "give exactly one of 'route' (a list of road ids) and 'road' (one road id)");
  }
  if (road.has("route")) {
    const YAML::Node r = node["route"];
    if (!r.IsSequence() || r.size() == 0 || r.size() > 10000) {
      road.fail("route", "must be a list of 1 to 10000 road ids");
    }
    for (std::size_t i = 0; i < r.size(); ++i) {
      if (!r[i].IsScalar() || r[i].Scalar().empty()) {
        road.fail("route[" + std::to_string(i) + "]", "must be a road id (a number or a string)");
      }
      route.push_back(r[i].Scalar());
    }
    road.touch("route");
  } else {
    route.push_back(road.string("road"));
  }
  const int lane = static_cast<int>(road.integer("lane", -1000, 1000, -1));
  if (lane == 0) road.fail("lane", "= 0 is the centre lane; allowed: a lane id other than 0");
  const double ds = road.number("ds_m", 0.1, 10.0, 1.0);
  std::vector<reference::LaneSample> pts;
  try {
    pts = reference::laneCentreLine(reference::readOpenDrive(xodr), route, lane, ds);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(file + ": field 'road' (type: opendrive): " + e.what());
  }
  reference::RoadCsv raw;
  raw.file = xodr;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    raw.line.push_back(static_cast<int>(i) + 1);
    raw.x_m.push_back(pts[i].x_m);
    raw.y_m.push_back(pts[i].y_m);
    raw.psi_rad.push_back(pts[i].heading_rad);
    left.emplace_back(pts[i].left_x_m, pts[i].left_y_m);
    right.emplace_back(pts[i].right_x_m, pts[i].right_y_m);
  }
  std::string ids;
  for (const std::string& id : route) ids += (ids.empty() ? "" : ",") + id;
  note = "opendrive route [" + ids + "] lane " + std::to_string(lane) + ", " +
         std::to_string(pts.size()) + " samples over " +
         std::to_string(pts.empty() ? 0.0 : pts.back().s_m) + " m; ";
  return raw;
}

// The fastest the speed section lets the truck drive (its speed_mps, speed_limit_mps,
// start_speed_mps): the curvature rate the reference may have comes from it. Read from the
// node, unvalidated (readSpeedProfile validates the same keys).
double topSpeed(const YAML::Node& node, double v_cruise) {
  double v = v_cruise;
  const YAML::Node speed = node["speed"];
  if (!speed || !speed.IsMap()) return v;
  for (const char* key : {"speed_limit_mps", "start_speed_mps"}) {
    const YAML::Node k = speed[key];
    if (!k || !k.IsScalar()) continue;
    try {
      const double x = k.as<double>();
      if (std::isfinite(x)) v = std::max(v, x);
    } catch (const YAML::Exception&) {
      // Not a number: readSpeedProfile reports it.
    }
  }
  return v;
}

// A map road (CSV centre line, or an OpenDRIVE lane's centre sampled into the same points):
// the reference fitted within road.fit_tolerance_m of the map where the truck can drive it
// (docs/references.md), the map's lane for the lane error, undrivable sections reported.
reference::Path readMapRoad(YamlMap& road, const YAML::Node& node, const std::string& file,
                            const std::string& type, double v_cruise, ScenarioRun& base,
                            std::vector<double>& limit_s, std::vector<double>& limit_v) {
  const sim::RunSpec& spec = base.spec;
  if (road.has("max_curvature_1pm")) {
    road.fail("max_curvature_1pm",
              "was removed (issue 11): the reference is now fitted within road.fit_tolerance_m "
              "of the map and limited to the truck's curvature and steering rate; delete the "
              "key (docs/references.md)");
  }
  std::string source;
  auto lane = std::make_shared<reference::MapLane>();
  const reference::RoadCsv raw =
      type == "csv"
          ? reference::readRoadCsv(resolveFile(road.string("file"), file))
          : readOpenDriveLane(road, node["road"], file, source, lane->left_edge, lane->right_edge);
  reference::LaneFitOptions o;
  // OpenDRIVE points are exact map geometry, a CSV's are measured.
  o.noise_std_m = road.number("noise_std_m", 0.0, 10.0, type == "csv" ? 0.05 : 0.0);
  o.tolerance_m = road.number("fit_tolerance_m", 0.005, 1.0, o.tolerance_m);
  // Drivable for this truck: 0.9 times the curvature of the CoG's path (the reference's
  // point) at full lock, tan(delta_max) / sqrt(L^2 + l_r^2 tan^2(delta_max)) (not the rear
  // axle's tan(delta_max) / L: 12 % (thesis truck) and 4.5 % (generic truck) more than full
  // lock gives at the CoG at delta_max = 0.7 rad, a path the truck could only follow at full lock
  // or not at all); curvature rate 0.9 delta_rate_max / (L v_top) (d kappa / d delta >= 1 / L where
  // l_r <= 0.8 L).
  const double L = base.vehicle.chassis.wheelbase();
  const double v_top = topSpeed(node, v_cruise);
  o.kappa_max_1pm = 0.9 * base.vehicle.chassis.kinematicCogCurvature(spec.controller.steer_max_rad);
  o.kappa_rate_max_1pm2 = 0.9 * spec.controller.steer_rate_max_rad_s / (L * v_top);
  reference::LaneFit fit;
  try {
    fit = reference::fitLane(raw, o);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(file + ": field 'road': " + e.what());
  }
  lane->file = raw.file;
  lane->centre = fit.map;
  base.lane_left_xy = lane->left_edge;  // the map's lane edges for the browser replay
  base.lane_right_xy = lane->right_edge;
  if (type == "opendrive") {
    double w = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < lane->left_edge.size(); ++i)
      w = std::min(w, (lane->left_edge[i] - lane->right_edge[i]).norm());
    if (std::isfinite(w)) lane->lane_width_m = w;
    // The edges at the map's samples (for the plots), the centre densified like a CSV's.
  } else if (road.has("lane_width_m")) {
    lane->lane_width_m = road.number("lane_width_m", 0.5, 10.0);
    const reference::Polyline& c = lane->centre;
    for (std::size_t i = 0; i < c.points().size(); ++i) {
      const std::size_t a = i == 0 ? 0 : i - 1, b = std::min(i + 1, c.points().size() - 1);
      const Eigen::Vector2d t = (c.points()[b] - c.points()[a]).normalized();
      const Eigen::Vector2d n(-t.y(), t.x());
      lane->left_edge.push_back(c.points()[i] + 0.5 * lane->lane_width_m * n);
      lane->right_edge.push_back(c.points()[i] - 0.5 * lane->lane_width_m * n);
    }
  }
  for (const reference::UndrivableSection& sec : fit.undrivable) {
    const std::string line = reference::describeUndrivable(raw.file, sec, o);
    if (!std::isfinite(sec.deviation_max_m)) {
      throw std::invalid_argument(line + ": refused (field 'road')");
    }
    if (sec.deviation_max_m > 0.5 * lane->lane_width_m) {
      throw std::invalid_argument(line + ", more than half the lane width (" +
                                  std::to_string(0.5 * lane->lane_width_m) +
                                  " m): refused (field 'road')");
    }
    base.road_warnings.push_back(line);
    base.spec.map_undrivable_s_m.emplace_back(sec.excluded_begin_m, sec.excluded_end_m);
  }
  base.map_lane = lane;
  base.spec.map_centre = std::shared_ptr<const reference::Polyline>(lane, &lane->centre);
  base.fit_deviation_mean_m = fit.deviation_mean_m;
  base.fit_deviation_max_m = fit.deviation_max_m;
  base.fit_deviation_max_drivable_m = fit.deviation_max_drivable_m;
  base.fit_undrivable_sections = static_cast<int>(fit.undrivable.size());
  char note[256];
  std::snprintf(note, sizeof note,
                "fit within %.3f m of the map (kappa <= %.4f 1/m, rate <= %.4f 1/m^2 at %.1f "
                "m/s): deviation mean %.4f m, max %.4f m, max where drivable %.4f m, "
                "max |kappa| %.4f 1/m, %zu undrivable section(s)",
                o.tolerance_m, o.kappa_max_1pm, o.kappa_rate_max_1pm2, v_top, fit.deviation_mean_m,
                fit.deviation_max_m, fit.deviation_max_drivable_m, fit.max_curvature_1pm,
                fit.undrivable.size());
  base.road_note = source + note;
  limit_s = fit.road.point_s_m;
  limit_v = fit.road.v_mps;
  return fit.road.path;
}

// The road: its path, and a CSV road's own speed limits (s, v) when it has them.
reference::Path readRoad(YamlMap& root, const YAML::Node& node, const std::string& file,
                         double v_cruise, ScenarioRun& base, std::vector<double>& limit_s,
                         std::vector<double>& limit_v) {
  YamlMap road = root.map("road");
  const std::string type =
      road.choice("type", {"straight", "lane_change", "turn", "csv", "opendrive"}, "straight");
  base.road_type = type;
  reference::Path path;
  if (type == "straight") {
    path = reference::makeStraight(0.0, 0.0, 0.0, road.number("length_m", 1.0, 1e5));
  } else if (type == "lane_change") {
    // continuous_curvature (the septic offset, the default) or the thesis' two Bezier curves.
    const bool bezier = road.choice("shape", {"continuous_curvature", "bezier"},
                                    "continuous_curvature") == "bezier";
    reference::LaneChangeSpec lc;
    lc.lane_width_m = road.number("lane_width_m", 0.5, 10.0, lc.lane_width_m);
    lc.lane_change_time_s = road.number("lane_change_time_s", 0.5, 60.0, lc.lane_change_time_s);
    if (bezier) {
      lc.c = road.number("c", 0.01, 0.99, lc.c);
    } else if (road.has("c")) {
      road.fail("c", "is the Bezier curves' parameter; allowed only with shape: bezier");
    }
    lc.side = side(road);
    lc.lead_in_m = road.number("lead_in_m", 0.0, 1e4, lc.lead_in_m);
    lc.lead_out_m = road.number("lead_out_m", 0.0, 1e4, lc.lead_out_m);
    lc.speed_mps = v_cruise;
    if (bezier) {
      path = reference::makeLaneChange(lc);
      const auto [first, second] = reference::laneChangeCurves(lc);
      base.control_points = {first.p0, first.p1, first.p2, second.p1, second.p2};
    } else {
      path = reference::makeSmoothLaneChange(lc);
    }
    base.lane_width_m = lc.lane_width_m;
  } else if (type == "turn") {
    // continuous_curvature (clothoid - arc - clothoid, the default) or the thesis' Bezier curve.
    const bool bezier = road.choice("shape", {"continuous_curvature", "bezier"},
                                    "continuous_curvature") == "bezier";
    const reference::Side turn_side = side(road);
    const double angle = road.number("turn_angle_deg", 1.0, 179.0, 90.0) * kDeg;
    if (bezier) {
      reference::TurnSpec t;
      t.side = turn_side;
      t.turn_angle_rad = angle;
      t.approach_length_m = road.number("approach_length_m", 0.0, 1e4, t.approach_length_m);
      t.entry_leg_m = road.number("entry_leg_m", 0.5, 1e3, t.entry_leg_m);
      t.exit_leg_m = road.number("exit_leg_m", 0.5, 1e3, t.exit_leg_m);
      t.exit_length_m = road.number("exit_length_m", 0.0, 1e4, t.exit_length_m);
      path = reference::makeTurn(t);
      const reference::QuadraticBezier b = reference::turnCurve(t);
      base.control_points = {b.p0, b.p1, b.p2};
    } else {
      for (const char* key : {"entry_leg_m", "exit_leg_m"}) {
        if (road.has(key)) {
          road.fail(key,
                    "belongs to the Bezier turn; allowed only with shape: bezier (the "
                    "continuous-curvature turn takes radius_m and clothoid_length_m)");
        }
      }
      reference::ClothoidTurnSpec t;
      t.side = turn_side;
      t.turn_angle_rad = angle;
      t.radius_m = road.number("radius_m", 1.0, 1e4, t.radius_m);
      t.clothoid_length_m = road.number("clothoid_length_m", 0.1, 1e3, t.clothoid_length_m);
      t.approach_length_m = road.number("approach_length_m", 0.0, 1e4, t.approach_length_m);
      t.exit_length_m = road.number("exit_length_m", 0.0, 1e4, t.exit_length_m);
      try {
        path = reference::makeClothoidTurn(t);
      } catch (const std::invalid_argument& e) {
        rethrowAsField(e, file, "road",
                       {{"clothoid_length_m", "clothoid_length_m"}, {"radius_m", "radius_m"}});
      }
    }
  } else {
    path = readMapRoad(road, node, file, type, v_cruise, base, limit_s, limit_v);
  }
  road.finish();

  return path;
}

// The speed profile along the path: constant, slower in the curve, or the road's.
reference::SpeedProfile readSpeedProfile(YamlMap& speed, const std::string& profile_kind,
                                         double v_cruise, const reference::Path& path,
                                         const std::vector<double>& limit_s,
                                         const std::vector<double>& limit_v,
                                         const std::string& file, const InitialStart& start) {
  reference::SpeedProfile profile = reference::SpeedProfile::constant(v_cruise);
  if (profile_kind != "road") {
    for (const char* key : {"stop_at_end", "stop_line_s_m"}) {
      if (speed.has(key)) speed.fail(key, "needs speed.profile: road");
    }
  }
  if (profile_kind == "constant" && start.has_speed && start.speed_mps != v_cruise) {
    // From the initial speed to speed_mps by the S-curve of eq. 4.4-4.6, then constant.
    const double a_max = speed.number("max_accel_mps2", 0.01, 10.0, 1.0);
    const double j_max = speed.number("max_jerk_mps3", 0.01, 100.0, 0.5);
    return reference::speedChangeProfile(start.s_m, start.speed_mps, v_cruise, a_max, j_max);
  }
  if (profile_kind == "curve" && start.has_speed && start.speed_mps != v_cruise) {
    speed.fail("profile",
               "= 'curve' starts at speed_mps; initial.speed_mps must equal it (or use "
               "profile: road)");
  }
  if (profile_kind == "curve") {
    reference::CurveSpeedSpec cs;
    cs.v_cruise_mps = v_cruise;
    cs.v_curve_mps = speed.number("curve_speed_mps", 0.1, 60.0, cs.v_curve_mps);
    cs.a_max_mps2 = speed.number("max_accel_mps2", 0.01, 10.0, cs.a_max_mps2);
    cs.jerk_max_mps3 = speed.number("max_jerk_mps3", 0.01, 100.0, cs.jerk_max_mps3);
    if (path.manoeuvreBegin() < 0.0)
      speed.fail("profile", "= 'curve' needs a road with a curve (type: turn)");
    if (cs.v_curve_mps < v_cruise && cs.a_max_mps2 > 0.0 && cs.jerk_max_mps3 > 0.0) {
      const double need =
          reference::speedChangeDistance(v_cruise, cs.v_curve_mps, cs.a_max_mps2, cs.jerk_max_mps3);
      if (need > path.manoeuvreBegin() + 1e-9) {
        speed.fail("curve_speed_mps",
                   "= " + std::to_string(cs.v_curve_mps) + ": the slow-down from " +
                       std::to_string(v_cruise) + " m/s needs " + std::to_string(need) +
                       " m before the curve, the approach (road.approach_length_m) is " +
                       std::to_string(path.manoeuvreBegin()) + " m; allowed: a longer approach");
      }
    }
    try {
      profile = reference::curveSpeedProfile(path, cs);
    } catch (const std::invalid_argument& e) {
      rethrowAsField(e, file, "speed",
                     {{"v_curve_mps", "curve_speed_mps"},
                      {"v_cruise_mps", "speed_mps"},
                      {"a_max_mps2", "max_accel_mps2"},
                      {"jerk_max_mps3", "max_jerk_mps3"}});
    }
  } else if (profile_kind == "road") {
    reference::RoadSpeedSpec rs;
    rs.speed_limit_mps = speed.number("speed_limit_mps", 0.1, 60.0, v_cruise);
    rs.lateral_accel_max_mps2 =
        speed.number("max_lateral_accel_mps2", 0.1, 10.0, rs.lateral_accel_max_mps2);
    rs.accel_max_mps2 = speed.number("max_accel_mps2", 0.01, 10.0, rs.accel_max_mps2);
    rs.decel_max_mps2 = speed.number("max_decel_mps2", 0.01, 10.0, rs.decel_max_mps2);
    rs.jerk_max_mps3 = speed.number("max_jerk_mps3", 0.01, 100.0, rs.jerk_max_mps3);
    rs.min_speed_mps = speed.number("min_speed_mps", 0.1, 60.0, rs.min_speed_mps);
    if (rs.min_speed_mps > rs.speed_limit_mps) {
      speed.fail("min_speed_mps", "= " + std::to_string(rs.min_speed_mps) +
                                      " is above speed.speed_limit_mps; allowed: up to it");
    }
    rs.start_speed_mps = speed.number("start_speed_mps", -1.0, 60.0, rs.start_speed_mps);
    if (start.has_speed) {
      if (speed.has("start_speed_mps")) {
        speed.fail("start_speed_mps", "and initial.speed_mps are both given; allowed: one of them");
      }
      rs.start_speed_mps = start.speed_mps;
    }
    if (rs.start_speed_mps > rs.speed_limit_mps) {
      speed.fail("start_speed_mps",
                 "= " + std::to_string(rs.start_speed_mps) +
                     " is above speed.speed_limit_mps; allowed: 0 (standstill) up to the limit, "
                     "or < 0 for the limit (also for initial.speed_mps)");
    }
    rs.start_s_m = start.s_m;
    const bool stop_at_end = speed.boolean("stop_at_end", false);
    if (speed.has("stop_line_s_m")) {
      if (stop_at_end) {
        speed.fail("stop_line_s_m", "and speed.stop_at_end: true are both given; allowed: one");
      }
      rs.stop_s_m = speed.number("stop_line_s_m", 0.0, path.length());
      if (!(rs.stop_s_m > start.s_m)) {
        speed.fail("stop_line_s_m", "= " + std::to_string(rs.stop_s_m) +
                                        " is not after the start (initial.s_m = " +
                                        std::to_string(start.s_m) + " m); allowed: beyond it");
      }
    } else if (stop_at_end) {
      rs.stop_s_m = path.length();
    }
    if (!limit_v.empty()) {  // the CSV's own speed-limit column, when it has one
      rs.limit_s_m = limit_s;
      rs.limit_mps = limit_v;
    }
    try {
      profile = reference::roadSpeedProfile(path, rs);
    } catch (const std::invalid_argument& e) {
      rethrowAsField(e, file, "speed",
                     {{"speed_limit_mps", "speed_limit_mps"},
                      {"lateral_accel_max_mps2", "max_lateral_accel_mps2"},
                      {"accel_max_mps2", "max_accel_mps2"},
                      {"decel_max_mps2", "max_decel_mps2"},
                      {"jerk_max_mps3", "max_jerk_mps3"},
                      {"min_speed_mps", "min_speed_mps"},
                      {"start_speed_mps", "start_speed_mps"},
                      {"stop_s_m", "stop_line_s_m"},
                      {"start_s_m", "initial.s_m"}});
    }
  }
  return profile;
}

// How the reference's heading and steering are built.
reference::ReferenceOptions readReferenceOptions(YamlMap& root, double dt_s) {
  reference::ReferenceOptions ro;
  ro.dt_s = dt_s;
  ro.steering = reference::SteeringReference::kDynamicSteadyState;
  if (auto r = root.optionalMap("reference")) {
    ro.steering = r->choice("steering", {"kinematic", "dynamic_steady_state"},
                            "dynamic_steady_state") == "kinematic"
                      ? reference::SteeringReference::kKinematic
                      : reference::SteeringReference::kDynamicSteadyState;
    ro.heading = r->choice("heading", {"waypoint_chord", "path_tangent"}, "waypoint_chord") ==
                         "waypoint_chord"
                     ? reference::HeadingReference::kWaypointChord
                     : reference::HeadingReference::kPathTangent;
    r->finish();
  }
  return ro;
}

std::vector<ScenarioRun> resolve(const YAML::Node& node, const std::string& file,
                                 const std::string& scenario, const std::string& variant,
                                 const ScenarioOverrides& ov) {
  YamlMap root(node, "", file);
  root.string("name");
  root.string("description", "");
  root.maps("variants");  // handled by the caller
  const std::vector<sim::PlantKind> plants = readPlants(root, node, ov);

  ScenarioRun base;
  base.scenario = scenario;
  base.variant = variant;
  const std::string vehicle_file =
      resolveFile(root.string("vehicle", "vehicles/thesis_truck.yaml"), file);
  base.vehicle = vehicle::loadVehicleFile(
      ov.vehicle_file.empty() ? vehicle_file : resolveFile(ov.vehicle_file, file));
  sim::RunSpec& spec = base.spec;
  spec.seed =
      static_cast<std::uint64_t>(root.integer("seed", 0, std::numeric_limits<long>::max(), 1));
  if (ov.seed >= 0) spec.seed = static_cast<std::uint64_t>(ov.seed);

  if (auto c = root.optionalMap("controller")) readController(*c, spec.controller);
  if (ov.horizon > 0) spec.controller.horizon = ov.horizon;
  std::vector<bool> on_road;
  InitialStart start;
  readRunSettings(root, spec, on_road, start);

  // Speed first: a lane change's geometry depends on it.
  YamlMap speed = root.map("speed");
  const std::string profile_kind =
      speed.choice("profile", {"constant", "curve", "road"}, "constant");
  const double v_cruise = speed.number("speed_mps", 0.1, 60.0, 10.0);

  std::vector<double> limit_s, limit_v;
  const reference::Path path = readRoad(root, node, file, v_cruise, base, limit_s, limit_v);
  if (!(start.s_m < path.length())) {
    throw std::invalid_argument(file + ": field 'initial.s_m' = " + std::to_string(start.s_m) +
                                " is not allowed; allowed: [0, " + std::to_string(path.length()) +
                                ") m (the road's length)");
  }
  // Vehicles `along: road` follow the run's own road geometry (arc length, not time).
  const auto road = std::make_shared<const reference::Path>(path);
  for (std::size_t i = 0; i < spec.vehicles.size(); ++i)
    if (on_road[i]) spec.vehicles[i].road = road;

  const reference::SpeedProfile profile =
      readSpeedProfile(speed, profile_kind, v_cruise, path, limit_s, limit_v, file, start);
  speed.finish();

  reference::ReferenceOptions ro = readReferenceOptions(root, spec.controller.dt_s);
  ro.start_s_m = start.s_m;
  // duration_s: a number, or `auto` = the time to drive the whole road.
  if (node["duration_s"] && node["duration_s"].IsScalar() &&
      node["duration_s"].Scalar() == "auto") {
    root.string("duration_s");
    spec.duration_s = std::floor(traverseTime(path, profile, start.s_m) / ro.dt_s) * ro.dt_s;
  } else {
    spec.duration_s = root.number("duration_s", 0.05, 3600.0);
  }
  if (auto r = root.optionalMap("randomize"))
    base.randomize = detail::readTrafficRandomization(*r, base);
  root.finish();
  spec.validate();

  // One reference per plant: a dynamic steady-state reference is that of the prediction model.
  std::vector<ScenarioRun> runs;
  for (auto p : plants) {
    ScenarioRun r = base;
    r.spec.plant = p;
    r.path = path;
    r.trajectory = reference::makeTrajectory(
        path, profile, sim::predictionParams(base.vehicle, p, spec.prediction_tyres), ro,
        spec.duration_s, spec.controller.horizon);
    r.spec.name =
        ov.name_prefix + scenario + (variant.empty() ? "" : "/" + variant) + "/" + sim::toString(p);
    // The plant starts from the reference (issue 11 item 5): refuse a start no truck can have.
    const std::string problem = sim::initialStateProblem(
        sim::initialState(r.trajectory, r.spec), r.vehicle, r.spec.controller.steer_max_rad);
    if (!problem.empty()) {
      throw std::invalid_argument(
          file + ": field 'initial': the plant's initial state, built from the reference at s = " +
          std::to_string(start.s_m) + " m of the road, is not physical: " + problem +
          " (a kink or a curvature spike where the road starts?)");
    }
    runs.push_back(std::move(r));
  }
  return runs;
}

}  // namespace

// Names become folder names and command-line arguments: letters, digits, '_', '-', '.' only.
static void checkName(const std::string& file, const std::string& field, const std::string& name) {
  bool ok = !name.empty() && name != "." && name != "..";
  for (char c : name)
    ok = ok && (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.');
  if (!ok) {
    throw std::invalid_argument(file + ": field '" + field + "' = '" +
                                truckmpc::detail::quoteForMessage(name) +
                                "' is not allowed; allowed: letters, digits, '_', '-', '.'");
  }
}

namespace {

// `node` with every override of `sets` applied (dotted keys; an index selects a list entry).
YAML::Node applySets(const YAML::Node& node,
                     const std::vector<std::pair<std::string, std::string>>& sets,
                     const std::string& file) {
  if (sets.empty()) return node;
  YAML::Node root = YAML::Clone(node);
  for (const auto& [key, text] : sets) {
    auto bad = [&, k = key](const std::string& what) {
      return std::invalid_argument(file + ": field '" + truckmpc::detail::quoteForMessage(k) +
                                   "' cannot be set: " + what);
    };
    std::vector<std::string> parts;
    std::string part;
    for (char c : key + ".") {
      if (c != '.') {
        part += c;
        continue;
      }
      if (part.empty()) throw bad("an empty name between dots");
      parts.push_back(part);
      part.clear();
    }
    if (parts.front() == "variants" || parts.front() == "name") {
      throw bad("'" + parts.front() + "' is not a parameter");
    }
    YAML::Node value;
    try {
      value = YAML::Load(text);
    } catch (const YAML::Exception& e) {
      throw bad("the value '" + truckmpc::detail::quoteForMessage(text) + "' is not YAML (" +
                e.msg + ")");
    }
    // Walk with a stack of nodes: yaml-cpp's operator[] on a copy refers to the same tree.
    std::vector<YAML::Node> chain = {root};
    for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
      YAML::Node cur = chain.back();
      const std::string& p = parts[i];
      if (cur.IsSequence()) {
        const bool digits =
            std::all_of(p.begin(), p.end(), [](char c) { return c >= '0' && c <= '9'; });
        if (!digits || p.size() > 6 || std::stoul(p) >= cur.size()) {
          throw bad("'" + p + "' is not an index of the list (size " + std::to_string(cur.size()) +
                    ")");
        }
        chain.push_back(cur[std::stoul(p)]);
      } else if (cur.IsMap() || cur.IsNull() || !cur.IsDefined()) {
        if (!cur[p]) cur[p] = YAML::Node(YAML::NodeType::Map);
        chain.push_back(cur[p]);
      } else {
        throw bad("'" + p + "' is inside a value that is not a mapping");
      }
    }
    YAML::Node last = chain.back();
    const std::string& leaf = parts.back();
    if (last.IsSequence()) {
      const bool digits =
          std::all_of(leaf.begin(), leaf.end(), [](char c) { return c >= '0' && c <= '9'; });
      if (!digits || leaf.size() > 6 || std::stoul(leaf) >= last.size()) {
        throw bad("'" + leaf + "' is not an index of the list (size " +
                  std::to_string(last.size()) + ")");
      }
      last[std::stoul(leaf)] = value;
    } else if (last.IsMap() || last.IsNull()) {
      last[leaf] = value;
    } else {
      throw bad("its parent is not a mapping");
    }
  }
  return root;
}

ScenarioFile loadScenario(const std::string& path, const ScenarioOverrides& ov) {
  const YAML::Node file_node = truckmpc::detail::loadYamlFile(path);
  // Without variants the overrides apply to the file; with them, to each merged variant.
  const YAML::Node node = file_node["variants"] ? file_node : applySets(file_node, ov.set, path);
  ScenarioFile out;
  out.path = path;
  {
    YamlMap root(node, "", path);
    out.name = root.string("name");
    checkName(path, "name", out.name);
    out.description = root.string("description", "");
  }
  const YAML::Node variants = node["variants"];
  if (!variants) {
    if (!ov.variant.empty()) {
      throw std::invalid_argument(path + ": --variant '" + ov.variant +
                                  "' given, but the file has no variants");
    }
    out.runs = resolve(node, path, out.name, "", ov);
    return out;
  }
  if (!variants.IsSequence() || variants.size() == 0) {
    throw std::invalid_argument(path + ": field 'variants' must be a non-empty list of mappings");
  }
  bool found = false;
  std::set<std::string> names;
  for (std::size_t i = 0; i < variants.size(); ++i) {
    const std::string where = "variants[" + std::to_string(i) + "]";
    if (!variants[i].IsMap() || !variants[i]["name"] || !variants[i]["name"].IsScalar()) {
      throw std::invalid_argument(path + ": field '" + where +
                                  ".name' is missing (every variant needs a name)");
    }
    const std::string vname = variants[i]["name"].Scalar();
    checkName(path, where + ".name", vname);
    // A second variant of the same name would write over the first one's folder.
    if (!names.insert(vname).second) {
      throw std::invalid_argument(path + ": field '" + where + ".name' = '" + vname +
                                  "' repeats an earlier variant's name; names must be unique");
    }
    if (!ov.variant.empty() && vname != ov.variant) continue;
    found = true;
    YAML::Node v = YAML::Clone(variants[i]);
    v.remove("name");
    YAML::Node merged = merge(node, v);
    merged.remove("variants");
    merged = applySets(merged, ov.set, path);
    try {
      auto runs = resolve(merged, path, out.name, vname, ov);
      for (auto& r : runs) out.runs.push_back(std::move(r));
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string(e.what()) + " (in variant '" + vname + "')");
    }
  }
  if (!found) {
    throw std::invalid_argument(path + ": no variant named '" +
                                truckmpc::detail::quoteForMessage(ov.variant) + "'");
  }
  return out;
}

}  // namespace

ScenarioFile loadScenarioFile(const std::string& path, const ScenarioOverrides& ov) {
  try {
    return loadScenario(path, ov);
  } catch (const YAML::Exception& e) {
    // A conversion the strict reader does not guard: never a bare "bad conversion".
    throw std::invalid_argument(path + ": " + e.msg);
  } catch (const std::bad_alloc&) {
    throw std::invalid_argument(path + ": out of memory while loading the scenario");
  } catch (const std::length_error& e) {
    throw std::invalid_argument(path + ": the scenario needs too much memory (" +
                                std::string(e.what()) + ")");
  }
}

}  // namespace truckmpc::io
