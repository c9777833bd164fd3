// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#include "truckmpc/io/run_output.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common/detail/file_io.hpp"
#include "io/detail/json_util.hpp"

namespace truckmpc::io {

namespace detail {

nlohmann::ordered_json number(double v) {
  if (!std::isfinite(v)) return nullptr;
  return v;
}

nlohmann::ordered_json errorsJson(const sim::ErrorMetrics& e) {
  nlohmann::ordered_json j;
  j["lateral_error_mean_m"] = number(e.lateral_mean_m);
  j["lateral_error_max_m"] = number(e.lateral_max_m);
  j["longitudinal_error_mean_m"] = number(e.longitudinal_mean_m);
  j["longitudinal_error_max_m"] = number(e.longitudinal_max_m);
  j["samples"] = e.samples;
  return j;
}

nlohmann::ordered_json innovationJson(const sim::InnovationStats& st) {
  nlohmann::ordered_json j;
  j["dim"] = st.dim;
  j["accepted"] = st.accepted;
  j["rejected"] = st.rejected;
  j["skipped_nonfinite"] = st.skipped_nonfinite;
  j["resets"] = st.resets;
  j["nis_mean"] = number(st.nisMean());
  nlohmann::ordered_json mean = nlohmann::ordered_json::array(),
                         sd = nlohmann::ordered_json::array();
  for (int i = 0; i < st.dim; ++i) {
    mean.push_back(number(st.mean(i)));
    sd.push_back(number(st.stddev(i)));
  }
  j["innovation_mean"] = mean;
  j["innovation_std"] = sd;
  return j;
}

// The state the controller saw against the truth, and the EKF's innovations.
nlohmann::ordered_json estimationJson(const sim::EstimationMetrics& e) {
  nlohmann::ordered_json j;
  j["position_rms_m"] = number(e.position_rms_m);
  j["cross_track_rms_m"] = number(e.cross_track_rms_m);
  j["heading_rms_rad"] = number(e.heading_rms_rad);
  j["speed_rms_mps"] = number(e.speed_rms_mps);
  j["yaw_rate_rms_rad_s"] = number(e.yaw_rate_rms_rad_s);
  if (e.gnss_position.dim > 0) {
    j["gnss_position"] = innovationJson(e.gnss_position);
    if (e.gnss_heading.accepted + e.gnss_heading.rejected > 0) {
      j["gnss_heading"] = innovationJson(e.gnss_heading);
    }
    if (e.gyro.accepted + e.gyro.rejected > 0) j["gyro"] = innovationJson(e.gyro);
    j["odometry_skipped"] = e.odometry_skipped;
    j["gyro_bias_true_rad_s"] = number(e.gyro_bias_true_rad_s);
    j["gyro_bias_estimate_rad_s"] = number(e.gyro_bias_estimate_rad_s);
    j["gyro_bias_std_rad_s"] = number(e.gyro_bias_std_rad_s);
    j["wheel_gain_true"] = number(e.wheel_gain_true);
    j["wheel_gain_estimate"] = number(e.wheel_gain_estimate);
  }
  return j;
}

template <int N>
nlohmann::ordered_json vecJson(const Eigen::Matrix<double, N, 1>& v) {
  nlohmann::ordered_json j = nlohmann::ordered_json::array();
  for (int i = 0; i < N; ++i) j.push_back(v[i]);
  return j;
}

nlohmann::ordered_json summaryObject(const ScenarioRun& run, const sim::RunResult& r) {
  const auto& m = r.metrics;
  const auto& s = r.spec;
  const auto& c = s.controller;
  nlohmann::ordered_json j;
  j["scenario"] = run.scenario;
  j["variant"] = run.variant;
  j["run"] = s.name;
  j["plant"] = sim::toString(s.plant);
  j["seed"] = s.seed;
  j["end"] = sim::toString(r.end);
  const nlohmann::ordered_json all = errorsJson(m.all);
  for (auto it = all.begin(); it != all.end(); ++it) {
    if (it.key() != "samples") j[it.key()] = it.value();
  }
  // Map roads: against the map's lane centre, and how far the fitted reference is from it.
  j["lane_error_mean_m"] = number(m.lane_error_mean_m);
  j["lane_error_max_m"] = number(m.lane_error_max_m);
  j["lane_error_max_drivable_m"] = number(m.lane_error_max_drivable_m);
  j["reference_map_deviation_mean_m"] = number(run.fit_deviation_mean_m);
  j["reference_map_deviation_max_m"] = number(run.fit_deviation_max_m);
  j["reference_map_deviation_max_drivable_m"] = number(run.fit_deviation_max_drivable_m);
  j["undrivable_sections"] = run.fit_undrivable_sections;
  j["road_warnings"] = run.road_warnings;
  j["manoeuvre"] = errorsJson(m.manoeuvre);
  j["speed_error_max_mps"] = number(m.speed_error_max_mps);
  j["max_lateral_accel_mps2"] = number(m.max_lateral_accel_mps2);
  j["max_load_transfer_ratio"] = number(m.max_load_transfer_ratio);
  j["wheel_lift_steps"] = m.wheel_lift_steps;
  j["max_roll_rad"] = number(m.max_roll_rad);
  j["max_abs_long_accel_mps2"] = number(m.max_abs_long_accel_mps2);
  j["max_jerk_mps3"] = number(m.max_jerk_mps3);
  j["max_steer_rate_rad_s"] = number(m.max_steer_rate_rad_s);
  if (s.position_noise_std_m > 0.0) j["estimation"] = estimationJson(m.estimation);
  j["min_gap_m"] = number(m.min_gap_m);
  j["min_gap_margin_m"] = number(m.min_gap_margin_m);
  j["safe_distance_violations"] = m.safe_distance_violations;
  j["collisions"] = m.collisions;
  j["first_collision_s"] = number(m.first_collision_s);
  j["min_bumper_gap_m"] = number(m.min_bumper_gap_m);
  j["min_time_to_collision_s"] = number(m.min_time_to_collision_s);
  j["emergency_braking_s"] = number(m.emergency_braking_s);
  j["min_speed_mps"] = number(m.min_speed_mps);
  j["time_to_trajectory_s"] = number(m.time_to_trajectory_s);
  j["qp_failures"] = m.qp_failures;
  j["fallback_steps"] = m.fallback_steps;
  j["control_steps"] = m.control_steps;
  nlohmann::ordered_json p;
  p["road"] = run.road_type;
  if (!run.road_note.empty()) p["road_smoothing"] = run.road_note;
  p["duration_s"] = s.duration_s;
  p["horizon"] = c.horizon;
  p["dt_s"] = c.dt_s;
  p["q_diag"] = vecJson<6>(c.q_diag);
  p["qf_diag"] = vecJson<6>(c.qf_diag);
  p["r_diag"] = vecJson<2>(c.r_diag);
  p["lateral_accel_limit"] = c.lateral_accel_limit;
  p["lateral_accel_transient"] = c.lateral_accel_transient;
  p["lateral_accel_steering_step"] = c.lateral_accel_steering_step;
  p["affine_residual"] = c.affine_residual;
  p["prediction_heading"] = vehicle::toString(c.model.heading);
  p["plant_heading"] = vehicle::toString(s.plant_heading);
  p["longitudinal_interface"] = sim::toString(s.longitudinal);
  p["prediction_tyres"] = sim::toString(s.prediction_tyres);
  p["initial_lateral_offset_m"] = s.initial_lateral_offset_m;
  p["position_noise_std_m"] = s.position_noise_std_m;
  p["estimator"] = s.position_noise_std_m > 0.0 ? sim::toString(s.estimator) : "none";
  if (s.position_noise_std_m > 0.0 &&
      (s.estimator == sim::EstimatorKind::kEkf || s.estimator == sim::EstimatorKind::kEkfDynamic)) {
    const auto& se = s.sensors;
    p["sensors"] = {{"gnss_rate_hz", se.gnss_rate_hz},
                    {"gnss_heading_std_rad", se.gnss_heading_std_rad},
                    {"imu_rate_hz", se.imu_rate_hz},
                    {"wheel_speed_std_mps", se.wheel_speed_std_mps},
                    {"wheel_speed_scale_error", se.wheel_speed_scale_error},
                    {"gyro_std_rad_s", se.gyro_std_rad_s},
                    {"gyro_bias_rad_s", se.gyro_bias_rad_s},
                    {"gyro_bias_walk_rad_s_sqrt_s", se.gyro_bias_walk_rad_s_sqrt_s},
                    {"map_heading_std_rad", se.map_heading_std_rad},
                    {"model_position_std_m_sqrt_s", se.model_position_std_m_sqrt_s}};
    if (s.estimator == sim::EstimatorKind::kEkfDynamic) {
      p["sensors"]["model_lateral_speed_std_mps_sqrt_s"] = se.model_lateral_speed_std_mps_sqrt_s;
      p["sensors"]["model_yaw_rate_std_rad_s_sqrt_s"] = se.model_yaw_rate_std_rad_s_sqrt_s;
    }
  }
  p["vehicles"] = static_cast<int>(s.vehicles.size());
  p["vehicle"] = run.vehicle.name;
  j["parameters"] = p;
  return j;
}

nlohmann::ordered_json timingObject(const ScenarioRun& run, const sim::RunResult& r) {
  const auto& m = r.metrics;
  nlohmann::ordered_json j;
  j["run"] = run.spec.name;
  j["controller_step_us"] = {{"mean", m.controller_step_us.mean},
                             {"median", m.controller_step_us.median},
                             {"p99", m.controller_step_us.p99},
                             {"max", m.controller_step_us.max}};
  j["sim_wall_time_s"] = m.sim_wall_time_s;
  j["real_time_factor"] = m.real_time_factor;
  return j;
}

}  // namespace detail

std::string summaryJson(const ScenarioRun& run, const sim::RunResult& result, int indent) {
  return detail::summaryObject(run, result).dump(indent) + "\n";
}

std::string timingJson(const ScenarioRun& run, const sim::RunResult& result, int indent) {
  return detail::timingObject(run, result).dump(indent) + "\n";
}

std::string timingCsv(const sim::RunResult& r) {
  std::ostringstream out;
  out.precision(9);
  out << "t_s,controller_step_us\n";
  for (const auto& row : r.trace) {
    out << row.t_s << ',';
    if (std::isfinite(row.controller_step_us)) {
      out << row.controller_step_us;
    } else {
      out << "nan";
    }
    out << '\n';
  }
  return out.str();
}

std::string traceCsv(const sim::RunResult& r) {
  std::ostringstream out;
  out.precision(9);
  out << "t_s,X_m,Y_m,psi_rad,vx_mps,vy_mps,yaw_rate_rad_s,X_ref_m,Y_ref_m,psi_ref_rad,vx_ref_mps,"
         "yaw_rate_ref_rad_s,a_cmd_mps2,delta_cmd_rad,a_ref_mps2,delta_ref_rad,lateral_error_m,"
         "longitudinal_error_m,lateral_accel_mps2,long_accel_mps2,gap_m,d_safe_m,qp_status,"
         "qp_iterations,fallback,gear,in_manoeuvre\n";
  auto num = [&](double v) {
    if (std::isfinite(v)) {
      out << v;
    } else {
      out << "nan";
    }
  };
  for (const auto& row : r.trace) {
    num(row.t_s);
    for (int i = 0; i < kNumStates; ++i) out << ',', num(row.z[i]);
    out << ',', num(row.z_ref[kX]);
    out << ',', num(row.z_ref[kY]);
    out << ',', num(row.z_ref[kPsi]);
    out << ',', num(row.z_ref[kVx]);
    out << ',', num(row.z_ref[kYawRate]);
    out << ',', num(row.u[kAccel]);
    out << ',', num(row.u[kSteer]);
    out << ',', num(row.u_ref[kAccel]);
    out << ',', num(row.u_ref[kSteer]);
    out << ',', num(row.lateral_error_m);
    out << ',', num(row.longitudinal_error_m);
    out << ',', num(row.lateral_accel_mps2);
    out << ',', num(row.long_accel_mps2);
    out << ',', num(row.gap_m);
    out << ',', num(row.d_safe_m);
    out << ',' << row.qp_status << ',' << row.qp_iterations << ',' << (row.fallback ? 1 : 0) << ','
        << row.gear << ',' << (row.in_manoeuvre ? 1 : 0) << '\n';
  }
  return out.str();
}

void writeFileAtomic(const std::string& path, const std::string& text) {
  truckmpc::detail::writeFileAtomic(path, text);
}

double qpFailureRate(const sim::RunMetrics& m) {
  if (m.control_steps <= 0) return 0.0;
  return static_cast<double>(std::max(m.qp_failures, m.fallback_steps)) / m.control_steps;
}

std::string mapLaneCsv(const reference::MapLane& lane) {
  std::ostringstream out;
  out.precision(10);
  out << "x_m,y_m\n";
  for (const Eigen::Vector2d& p : lane.centre.points()) out << p.x() << ',' << p.y() << '\n';
  return out.str();
}

std::string mapLaneEdgesCsv(const reference::MapLane& lane) {
  std::ostringstream out;
  out.precision(10);
  out << "left_x_m,left_y_m,right_x_m,right_y_m\n";
  const std::size_t n = std::min(lane.left_edge.size(), lane.right_edge.size());
  for (std::size_t i = 0; i < n; ++i) {
    out << lane.left_edge[i].x() << ',' << lane.left_edge[i].y() << ',' << lane.right_edge[i].x()
        << ',' << lane.right_edge[i].y() << '\n';
  }
  return out.str();
}

void writeRunOutputs(const std::string& dir, const ScenarioRun& run, const sim::RunResult& result) {
  std::filesystem::create_directories(dir);
  if (run.map_lane) {
    writeFileAtomic(dir + "/map_lane.csv", mapLaneCsv(*run.map_lane));
    if (!run.map_lane->left_edge.empty())
      writeFileAtomic(dir + "/map_lane_edges.csv", mapLaneEdgesCsv(*run.map_lane));
  }
  writeFileAtomic(dir + "/trace.csv", traceCsv(result));
  writeFileAtomic(dir + "/summary.json", summaryJson(run, result));
  writeFileAtomic(dir + "/timing.json", timingJson(run, result));
  writeFileAtomic(dir + "/timing.csv", timingCsv(result));
}

}  // namespace truckmpc::io
