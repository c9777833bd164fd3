// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// The closed-loop simulator: the scripted vehicles' closed forms, the metrics of a synthetic trace
// with known answers, and short closed loops of every scenario family on the bicycle plant (the
// bounds are the GCDC accuracy of table 5.3, the safe-distance rule of eq. 3.29-3.30 and the
// geometry of the roads), plus determinism.

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "truckmpc/reference/scenarios.hpp"
#include "truckmpc/reference/speed_profile.hpp"
#include "truckmpc/reference/trajectory.hpp"
#include "truckmpc/sim/simulator.hpp"
#include "truckmpc/vehicle/vehicle_file.hpp"

namespace truckmpc::sim {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kGcdcAccuracyM = 0.2;  // lateral accuracy of the GCDC, thesis table 5.3 [m]
// Thesis table 6.2: the slowest time to trajectory of the thesis' controller from a 1.3 m start
// offset, over its three weight sets (Q_psi = Q_psidot = 20) [s].
constexpr double kThesisSlowestRecoveryS = 4.5;
constexpr double kOnTrajectoryM = 0.1;  // "on the trajectory": |lateral error| < 0.1 m

// Bounds on the time to trajectory from a start offset y0 (heading along the path, no lateral
// speed) that a correct controller must meet:
// - from below, kinematics: the lateral error must fall by |y0| - 0.1 m starting at rest, and
//   its second derivative is the acceleration across the path, never above the magnitude of
//   the acceleration vector, itself at most hypot(max|a_y|, max|a_x|) of the run (plant truth,
//   every plant step). So it takes at least sqrt(2 (|y0| - 0.1) / a) (accelerating all the way;
//   having to stop on the line only lengthens it). Shorter would mean the metric or the plant
//   is wrong.
// - from above, the thesis: its controller on the same truck recovers from 1.3 m within
//   4.5 s (table 6.2, every weight set); ours must not be slower.
void expectRecoveryTimeWithinPhysics(const RunResult& r, double y0) {
  const double t = r.metrics.time_to_trajectory_s;
  ASSERT_TRUE(std::isfinite(t)) << "never recovered";
  const double a = std::hypot(r.metrics.max_lateral_accel_mps2, r.metrics.max_abs_long_accel_mps2);
  ASSERT_GT(a, 0.0);
  EXPECT_GE(t, std::sqrt(2.0 * (std::abs(y0) - kOnTrajectoryM) / a)) << "max |a| " << a;
  EXPECT_LE(t, kThesisSlowestRecoveryS);
}

bool sameBits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

// Lateral offset of (x, y) from the line through (x0, y0) with heading h, left positive.
double lateralOffset(double x, double y, double x0, double y0, double h) {
  return -(x - x0) * std::sin(h) + (y - y0) * std::cos(h);
}

// ---------------------------------------------------------------------------------------------
// poseAt: closed forms of the scripted motion.

TEST(PoseAt, ConstantSpeedMovesAlongItsHeading) {
  ScriptedVehicle v;
  v.x_m = 10.0;
  v.y_m = 2.0;
  v.heading_rad = 0.3;
  v.speed_mps = 9.0;
  for (double t : {0.0, 1.0, 4.0, 37.5}) {
    const VehiclePose p = poseAt(v, t);
    EXPECT_NEAR(p.x_m, 10.0 + 9.0 * t * std::cos(0.3), 1e-9) << "t = " << t;
    EXPECT_NEAR(p.y_m, 2.0 + 9.0 * t * std::sin(0.3), 1e-9) << "t = " << t;
    EXPECT_NEAR(p.heading_rad, 0.3, 1e-12) << "t = " << t;
    EXPECT_NEAR(p.speed_mps, 9.0, 1e-12) << "t = " << t;
  }
}

TEST(PoseAt, SpeedChangeIntegratesThePiecewiseLinearSpeed) {
  // 10 m/s, from t = 6 s braking at 0.5 m/s^2 to 9 m/s (a 2 s ramp), then 9 m/s.
  ScriptedVehicle v;
  v.speed_mps = 10.0;
  v.speed_changes.push_back({6.0, 9.0, 0.5});
  auto distance = [](double t) {
    if (t <= 6.0) return 10.0 * t;
    if (t <= 8.0) {
      const double tau = t - 6.0;
      return 60.0 + 10.0 * tau - 0.25 * tau * tau;
    }
    return 60.0 + 20.0 - 1.0 + 9.0 * (t - 8.0);
  };
  auto speed = [](double t) { return t <= 6.0 ? 10.0 : (t <= 8.0 ? 10.0 - 0.5 * (t - 6.0) : 9.0); };
  for (double t : {0.0, 3.0, 6.0, 6.5, 7.0, 7.999, 8.0, 8.5, 12.0, 100.0}) {
    const VehiclePose p = poseAt(v, t);
    EXPECT_NEAR(p.x_m, distance(t), 1e-9) << "t = " << t;
    EXPECT_NEAR(p.y_m, 0.0, 1e-12) << "t = " << t;
    EXPECT_NEAR(p.speed_mps, speed(t), 1e-9) << "t = " << t;
    EXPECT_NEAR(p.heading_rad, 0.0, 1e-12) << "t = " << t;
  }
}

TEST(PoseAt, TwoSpeedChangesInSequence) {
  // 10 -> 9 at 0.5 m/s^2 from t = 6 (ends at 8), then 9 -> 11 at 1 m/s^2 from t = 10 (ends at 12).
  ScriptedVehicle v;
  v.speed_mps = 10.0;
  v.speed_changes.push_back({6.0, 9.0, 0.5});
  v.speed_changes.push_back({10.0, 11.0, 1.0});
  const double s8 = 79.0, s10 = s8 + 18.0;
  EXPECT_NEAR(poseAt(v, 10.0).x_m, s10, 1e-9);
  EXPECT_NEAR(poseAt(v, 11.0).x_m, s10 + 9.0 + 0.5, 1e-9);
  EXPECT_NEAR(poseAt(v, 11.0).speed_mps, 10.0, 1e-9);
  EXPECT_NEAR(poseAt(v, 12.0).x_m, s10 + 18.0 + 2.0, 1e-9);
  EXPECT_NEAR(poseAt(v, 15.0).x_m, s10 + 20.0 + 33.0, 1e-9);
  EXPECT_NEAR(poseAt(v, 15.0).speed_mps, 11.0, 1e-9);
}

TEST(PoseAt, LaneShiftFollowsTheCosineProfile) {
  // 3.5 m to the left over 6 s from t = 2 s, on a lane heading 0.5 rad, at 10 m/s.
  const double h = 0.5, v0 = 10.0;
  ScriptedVehicle v;
  v.x_m = 5.0;
  v.y_m = -3.0;
  v.heading_rad = h;
  v.speed_mps = v0;
  v.lane_shifts.push_back({2.0, 3.5, 6.0});
  auto offset = [&](double t) {
    const VehiclePose p = poseAt(v, t);
    return lateralOffset(p.x_m, p.y_m, v.x_m, v.y_m, h);
  };
  auto along = [&](double t) {
    const VehiclePose p = poseAt(v, t);
    return std::cos(h) * (p.x_m - v.x_m) + std::sin(h) * (p.y_m - v.y_m);
  };
  EXPECT_NEAR(offset(0.0), 0.0, 1e-12);
  EXPECT_NEAR(offset(1.9), 0.0, 1e-12);
  EXPECT_NEAR(offset(5.0), 1.75, 1e-9);  // mid-time: half the offset
  EXPECT_NEAR(offset(8.0), 3.5, 1e-9);
  EXPECT_NEAR(offset(20.0), 3.5, 1e-9);
  EXPECT_NEAR(along(5.0), v0 * 5.0, 1e-9);  // the shift does not change the progress along the lane
  // Heading: the lane's before and after; at mid-time the lateral rate is its peak pi A / (2 T).
  EXPECT_NEAR(poseAt(v, 1.0).heading_rad, h, 1e-12);
  EXPECT_NEAR(poseAt(v, 9.0).heading_rad, h, 1e-12);
  const double peak_rate = std::numbers::pi * 3.5 / (2.0 * 6.0);
  EXPECT_NEAR(poseAt(v, 5.0).heading_rad, h + std::atan2(peak_rate, v0), 1e-9);
  EXPECT_GT(poseAt(v, 5.0).heading_rad, h);
}

TEST(PoseAt, NegativeLaneShiftGoesRight) {
  ScriptedVehicle v;
  v.speed_mps = 10.0;
  v.lane_shifts.push_back({0.0, -3.5, 6.0});
  EXPECT_NEAR(poseAt(v, 3.0).y_m, -1.75, 1e-9);
  EXPECT_NEAR(poseAt(v, 7.0).y_m, -3.5, 1e-9);
  EXPECT_LT(poseAt(v, 3.0).heading_rad, 0.0);
}

// ---------------------------------------------------------------------------------------------
// computeMetrics on a synthetic trace with known answers.

constexpr double kDt = 0.05;

std::vector<TraceRow> syntheticTrace(const std::vector<double>& lat,
                                     const std::vector<double>& lon) {
  std::vector<TraceRow> trace(lat.size());
  for (std::size_t i = 0; i < lat.size(); ++i) {
    auto& r = trace[i];
    r.t_s = static_cast<double>(i) * kDt;
    r.z = State::Zero();
    r.z_ref = State::Zero();
    r.z[kVx] = 10.0;
    r.z_ref[kVx] = 10.0;
    r.u = Input::Zero();
    r.u_ref = Input::Zero();
    r.lateral_error_m = lat[i];
    r.longitudinal_error_m = lon[i];
    r.qp_status = static_cast<int>(qp::QpStatus::kSolved);
  }
  return trace;
}

TEST(ComputeMetrics, ErrorsSpeedJerkAndManoeuvreWindow) {
  const std::vector<double> lat = {0.3, -0.2, 0.15, -0.05, 0.02, 0.0, 0.01, -0.03, 0.0, 0.0};
  const std::vector<double> lon = {-0.5, 0.4, 0.1, 0.0, -0.2, 0.3, 0.0, 0.0, 0.05, -0.05};
  auto trace = syntheticTrace(lat, lon);
  for (int i = 2; i <= 5; ++i) trace[i].in_manoeuvre = true;
  trace[4].z[kVx] = 10.7;  // speed error 0.7
  trace[7].z[kVx] = 9.4;   // speed error 0.6
  trace[5].long_accel_mps2 = 0.2;
  trace[6].long_accel_mps2 = -0.3;  // jump of 0.5 in one step, then 0.3 back to 0
  trace[3].controller_step_us = 40.0;

  const RunMetrics m = computeMetrics(trace, kDt);
  double lat_sum = 0.0, lon_sum = 0.0;
  for (double x : lat) lat_sum += std::abs(x);
  for (double x : lon) lon_sum += std::abs(x);
  EXPECT_EQ(m.all.samples, 10);
  EXPECT_NEAR(m.all.lateral_mean_m, lat_sum / 10.0, 1e-15);
  EXPECT_NEAR(m.all.lateral_max_m, 0.3, 1e-15);
  EXPECT_NEAR(m.all.longitudinal_mean_m, lon_sum / 10.0, 1e-15);
  EXPECT_NEAR(m.all.longitudinal_max_m, 0.5, 1e-15);

  EXPECT_EQ(m.manoeuvre.samples, 4);
  EXPECT_NEAR(m.manoeuvre.lateral_mean_m, (0.15 + 0.05 + 0.02 + 0.0) / 4.0, 1e-15);
  EXPECT_NEAR(m.manoeuvre.lateral_max_m, 0.15, 1e-15);
  EXPECT_NEAR(m.manoeuvre.longitudinal_mean_m, (0.1 + 0.0 + 0.2 + 0.3) / 4.0, 1e-15);
  EXPECT_NEAR(m.manoeuvre.longitudinal_max_m, 0.3, 1e-15);

  EXPECT_NEAR(m.speed_error_max_mps, 0.7, 1e-12);
  EXPECT_NEAR(m.max_jerk_mps3, 0.5 / kDt, 1e-9);
  // Last |lateral error| >= 0.1 at row 2 (t = 0.10 s): on the trajectory from the next sample on.
  EXPECT_NEAR(m.time_to_trajectory_s, 3 * kDt, 1e-12);
  EXPECT_EQ(m.qp_failures, 0);
  EXPECT_EQ(m.fallback_steps, 0);
  EXPECT_EQ(m.safe_distance_violations, 0);
  EXPECT_TRUE(std::isnan(m.min_gap_m));  // the rule never applied
  EXPECT_TRUE(std::isnan(m.min_gap_margin_m));
  EXPECT_EQ(m.control_steps, 10);
  EXPECT_NEAR(m.controller_step_us.max, 40.0, 1e-12);
  EXPECT_NEAR(m.controller_step_us.mean, 4.0, 1e-12);
  EXPECT_NEAR(m.controller_step_us.median, 0.0, 1e-12);
}

TEST(ComputeMetrics, NoManoeuvreWindowHasNoSamples) {
  const RunMetrics m = computeMetrics(syntheticTrace({0.01, 0.02}, {0.0, 0.0}), kDt);
  EXPECT_EQ(m.manoeuvre.samples, 0);
  EXPECT_EQ(m.manoeuvre.lateral_mean_m, 0.0);
  EXPECT_FALSE(std::isnan(m.manoeuvre.lateral_mean_m));
}

TEST(ComputeMetrics, TimeToTrajectory) {
  // Always on the trajectory: 0.
  EXPECT_EQ(computeMetrics(syntheticTrace({0.05, -0.09, 0.0}, {0, 0, 0}), kDt).time_to_trajectory_s,
            0.0);
  // Never recovered (the last sample is off): NaN.
  EXPECT_TRUE(std::isnan(
      computeMetrics(syntheticTrace({0.0, 0.0, 0.5}, {0, 0, 0}), kDt).time_to_trajectory_s));
  EXPECT_TRUE(std::isnan(
      computeMetrics(syntheticTrace({1.3, 1.0, 0.5}, {0, 0, 0}), kDt).time_to_trajectory_s));
  // Back within 0.1 m, then off again, then back: the last excursion counts.
  const RunMetrics m =
      computeMetrics(syntheticTrace({1.3, 0.05, 0.0, -0.12, 0.0, 0.0}, {0, 0, 0, 0, 0, 0}), kDt);
  EXPECT_NEAR(m.time_to_trajectory_s, 4 * kDt, 1e-12);
  // Exactly 0.1 m is not below 0.1 m.
  const RunMetrics b = computeMetrics(syntheticTrace({0.1, 0.0, 0.0}, {0, 0, 0}), kDt);
  EXPECT_NEAR(b.time_to_trajectory_s, kDt, 1e-12);
  // Measured from the first sample of the trace, whatever its time stamp.
  auto late = syntheticTrace({0.5, 0.0, 0.0}, {0, 0, 0});
  for (auto& r : late) r.t_s += 7.0;
  EXPECT_NEAR(computeMetrics(late, kDt).time_to_trajectory_s, kDt, 1e-12);
}

TEST(ComputeMetrics, GapMarginViolationsFailuresAndFallbacks) {
  auto trace = syntheticTrace(std::vector<double>(8, 0.0), std::vector<double>(8, 0.0));
  // The rule applies at rows 2..6 only.
  const double gap[] = {30.0, 25.0, 19.0, 21.5, 18.0};
  for (int i = 0; i < 5; ++i) {
    trace[2 + i].gap_m = gap[i];
    trace[2 + i].d_safe_m = 20.0;
  }
  trace[1].qp_status = static_cast<int>(qp::QpStatus::kInfeasible);
  trace[5].qp_status = static_cast<int>(qp::QpStatus::kIterationLimit);
  trace[5].fallback = true;
  const RunMetrics m = computeMetrics(trace, kDt);
  EXPECT_NEAR(m.min_gap_m, 18.0, 1e-12);
  EXPECT_NEAR(m.min_gap_margin_m, -2.0, 1e-12);
  EXPECT_EQ(m.safe_distance_violations, 2);  // 19 and 18 m are below 20 m
  EXPECT_EQ(m.qp_failures, 2);
  EXPECT_EQ(m.fallback_steps, 1);
}

TEST(ComputeMetrics, MinGapMarginIsTheMinimumOfGapMinusDsafe) {
  // The smallest gap and the smallest margin need not be at the same instant.
  auto trace = syntheticTrace({0.0, 0.0}, {0.0, 0.0});
  trace[0].gap_m = 22.0;
  trace[0].d_safe_m = 21.0;  // margin 1
  trace[1].gap_m = 25.0;
  trace[1].d_safe_m = 24.5;  // margin 0.5
  const RunMetrics m = computeMetrics(trace, kDt);
  EXPECT_NEAR(m.min_gap_m, 22.0, 1e-12);
  EXPECT_NEAR(m.min_gap_margin_m, 0.5, 1e-12);
  EXPECT_EQ(m.safe_distance_violations, 0);
}

// ---------------------------------------------------------------------------------------------
// statsOf

TEST(StatsOf, MedianOfOddAndEvenCounts) {
  const Stats odd = statsOf({3.0, 1.0, 2.0});
  EXPECT_DOUBLE_EQ(odd.median, 2.0);
  EXPECT_DOUBLE_EQ(odd.mean, 2.0);
  EXPECT_DOUBLE_EQ(odd.max, 3.0);
  const Stats even = statsOf({4.0, 1.0, 3.0, 2.0});
  EXPECT_DOUBLE_EQ(even.median, 2.5);
  EXPECT_DOUBLE_EQ(even.mean, 2.5);
  EXPECT_DOUBLE_EQ(even.max, 4.0);
  const Stats one = statsOf({7.0});
  EXPECT_DOUBLE_EQ(one.median, 7.0);
  EXPECT_DOUBLE_EQ(one.p99, 7.0);
  EXPECT_DOUBLE_EQ(one.max, 7.0);
}

TEST(StatsOf, P99IsTheNearestRank) {
  // Nearest rank: the smallest value with at least 99 % of the samples at or below it.
  std::vector<double> v;
  for (int i = 100; i >= 1; --i) v.push_back(i);
  const Stats s = statsOf(v);
  EXPECT_DOUBLE_EQ(s.p99, 99.0);
  EXPECT_DOUBLE_EQ(s.max, 100.0);
  EXPECT_DOUBLE_EQ(s.median, 50.5);
  EXPECT_DOUBLE_EQ(s.mean, 50.5);
  std::vector<double> w;
  for (int i = 1; i <= 1000; ++i) w.push_back(i);
  EXPECT_DOUBLE_EQ(statsOf(w).p99, 990.0);
  // Fewer than 100 samples: p99 is the maximum.
  EXPECT_DOUBLE_EQ(statsOf({1.0, 5.0, 2.0, 9.0, 3.0}).p99, 9.0);
}

TEST(StatsOf, EmptyIsZero) {
  const Stats s = statsOf({});
  EXPECT_EQ(s.mean, 0.0);
  EXPECT_EQ(s.median, 0.0);
  EXPECT_EQ(s.p99, 0.0);
  EXPECT_EQ(s.max, 0.0);
}

// ---------------------------------------------------------------------------------------------
// RunSpec::validate

void expectRejected(const RunSpec& spec, const std::string& field) {
  try {
    spec.validate();
    ADD_FAILURE() << "accepted a bad " << field;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
  }
}

// A re-timing threshold must be a positive distance: a negative one re-times the reference to
// behind the truck whenever it is held back, NaN silently disables the re-timing.
TEST(RunSpecValidate, RejectsABadRetimeThreshold) {
  for (double v : {-1.0, kNan}) {
    RunSpec s;
    s.retime_threshold_m = v;
    expectRejected(s, "retime_threshold_m");
  }
}

TEST(RunSpecValidate, DefaultsAreValid) {
  EXPECT_NO_THROW(RunSpec{}.validate());
}

TEST(RunSpecValidate, RejectsBadFieldsByName) {
  for (double d : {0.0, -1.0, kNan, std::numeric_limits<double>::infinity()}) {
    RunSpec s;
    s.duration_s = d;
    expectRejected(s, "duration_s");
  }
  for (double n : {-0.1, kNan}) {
    RunSpec s;
    s.position_noise_std_m = n;
    expectRejected(s, "position_noise_std_m");
  }
  for (double o : {kNan, std::numeric_limits<double>::infinity()}) {
    RunSpec s;
    s.initial_lateral_offset_m = o;
    expectRejected(s, "initial_lateral_offset_m");
  }
  {
    RunSpec s;
    s.bicycle_dt_s = 0.0;
    expectRejected(s, "bicycle_dt_s");
  }
  {
    RunSpec s;
    s.steering_actuator_rate_rad_s = -1.0;
    expectRejected(s, "steering_actuator_rate_rad_s");
  }
  {
    RunSpec s;
    ScriptedVehicle v;
    v.name = "lead";
    v.speed_mps = -2.0;
    s.vehicles.push_back(v);
    expectRejected(s, "speed_mps");
  }
  {
    RunSpec s;
    s.controller.horizon = 0;
    expectRejected(s, "horizon");
  }
}

// ---------------------------------------------------------------------------------------------
// Closed loops on the bicycle plant.

const vehicle::VehicleParams& truck() {
  static const vehicle::VehicleParams p = vehicle::loadDefaultTruck();
  return p;
}

// The reference the scenario files build: dynamic steady-state steering of the prediction model.
reference::Trajectory makeReference(const reference::Path& path,
                                    const reference::SpeedProfile& profile, const RunSpec& spec) {
  reference::ReferenceOptions ro;
  ro.dt_s = spec.controller.dt_s;
  ro.steering = reference::SteeringReference::kDynamicSteadyState;
  return reference::makeTrajectory(path, profile,
                                   predictionParams(truck(), spec.plant, spec.prediction_tyres), ro,
                                   spec.duration_s, spec.controller.horizon);
}

RunSpec bicycleSpec(double duration_s) {
  truckmpc::sim::RunSpec s;
  s.plant = PlantKind::kBicycle;
  s.duration_s = duration_s;
  return s;
}

bool finite(const State& z) {
  return z.allFinite();
}

// Runs the loop, which must not throw, and checks the trace has no NaN where a number is due.
RunResult runLoop(const reference::Trajectory& ref, const RunSpec& spec) {
  RunResult r;
  EXPECT_NO_THROW(r = run(truck(), ref, spec));
  const int steps = static_cast<int>(std::floor(spec.duration_s / spec.controller.dt_s + 1e-9));
  EXPECT_EQ(static_cast<int>(r.trace.size()), steps);
  EXPECT_EQ(r.metrics.control_steps, steps);
  int bad = 0;
  for (const auto& row : r.trace) {
    const bool ok = std::isfinite(row.t_s) && finite(row.z) && finite(row.z_ref) &&
                    row.u.allFinite() && row.u_ref.allFinite() &&
                    std::isfinite(row.lateral_error_m) && std::isfinite(row.longitudinal_error_m) &&
                    std::isfinite(row.lateral_accel_mps2) && std::isfinite(row.long_accel_mps2) &&
                    std::isfinite(row.controller_step_us) &&
                    std::isfinite(row.gap_m) == std::isfinite(row.d_safe_m);
    if (!ok && bad++ < 3) ADD_FAILURE() << spec.name << ": non-finite trace row at t = " << row.t_s;
  }
  EXPECT_EQ(bad, 0);
  for (double v : {r.metrics.all.lateral_mean_m, r.metrics.all.lateral_max_m,
                   r.metrics.all.longitudinal_mean_m, r.metrics.all.longitudinal_max_m,
                   r.metrics.speed_error_max_mps, r.metrics.max_lateral_accel_mps2,
                   r.metrics.max_abs_long_accel_mps2, r.metrics.max_jerk_mps3}) {
    EXPECT_TRUE(std::isfinite(v)) << spec.name;
  }
  return r;
}

reference::Path straightRoad(double length_m) {
  return reference::makeStraight(0.0, 0.0, 0.0, length_m);
}

reference::LaneChangeSpec laneChange(double lead_out_m) {
  reference::LaneChangeSpec lc;
  lc.lane_width_m = 3.5;
  lc.lane_change_time_s = 6.0;
  lc.speed_mps = 10.0;
  lc.lead_in_m = 50.0;
  lc.lead_out_m = lead_out_m;
  return lc;
}

TEST(ClosedLoopBicycle, StraightRoadIsTrackedExactly) {
  RunSpec spec = bicycleSpec(15.0);
  spec.name = "straight";
  const auto ref =
      makeReference(straightRoad(400.0), reference::SpeedProfile::constant(10.0), spec);
  const RunResult r = runLoop(ref, spec);
  const RunMetrics& m = r.metrics;
  EXPECT_LE(m.all.lateral_max_m, 1e-3);
  EXPECT_LE(m.speed_error_max_mps, 0.5);
  EXPECT_EQ(m.qp_failures, 0);
  EXPECT_EQ(m.fallback_steps, 0);
  EXPECT_EQ(m.manoeuvre.samples, 0);  // a straight road has no manoeuvre
  EXPECT_EQ(m.time_to_trajectory_s, 0.0);
  EXPECT_TRUE(std::isnan(m.min_gap_m));  // no vehicles: the rule never applies
  EXPECT_EQ(m.safe_distance_violations, 0);
  // A straight road needs no steering (below 1 mrad, the size of the numerical noise we allow).
  for (const auto& row : r.trace) ASSERT_LE(std::abs(row.u[kSteer]), 1e-3) << "t = " << row.t_s;
}

TEST(ClosedLoopBicycle, LaneChangeWithinGcdcAccuracy) {
  RunSpec spec = bicycleSpec(16.0);  // 5 s lead-in, 6 s lane change, 5 s in the new lane
  spec.name = "lane_change";
  const auto ref = makeReference(reference::makeLaneChange(laneChange(200.0)),
                                 reference::SpeedProfile::constant(10.0), spec);
  ASSERT_GT(ref.manoeuvre_begin, 0);
  ASSERT_LT(ref.manoeuvre_end + 60,
            static_cast<int>(std::lround(spec.duration_s / spec.controller.dt_s)))
      << "the run must end well after the lane change";
  const RunResult r = runLoop(ref, spec);
  const RunMetrics& m = r.metrics;
  EXPECT_LE(m.all.lateral_max_m, kGcdcAccuracyM);
  EXPECT_GT(m.manoeuvre.samples, 0);
  EXPECT_LE(m.manoeuvre.lateral_max_m, m.all.lateral_max_m);
  EXPECT_EQ(m.qp_failures, 0);
  EXPECT_LE(m.speed_error_max_mps, 0.5);
  EXPECT_LE(m.max_lateral_accel_mps2, 2.0 + 0.1);  // the soft GCDC limit, table 5.3
  // At the end the truck is in the left lane, one lane width (3.5 m) to the left, heading along it.
  const State& end = r.trace.back().z;
  EXPECT_NEAR(end[kY], 3.5, kGcdcAccuracyM);
  EXPECT_NEAR(end[kPsi], 0.0, 0.05);
}

TEST(ClosedLoopBicycle, TurnWithinGcdcAccuracyAndEndsHeadingNorth) {
  RunSpec spec = bicycleSpec(24.0);
  spec.name = "turn";
  reference::TurnSpec t;
  t.side = reference::Side::kLeft;
  t.approach_length_m = 100.0;
  t.entry_leg_m = 30.0;
  t.exit_leg_m = 30.0;
  t.exit_length_m = 150.0;
  const reference::Path path = reference::makeTurn(t);
  reference::CurveSpeedSpec cs;
  cs.v_cruise_mps = 10.0;
  cs.v_curve_mps = 6.0;
  cs.a_max_mps2 = 0.7;
  cs.jerk_max_mps3 = 0.5;
  const auto ref = makeReference(path, reference::curveSpeedProfile(path, cs), spec);
  ASSERT_GT(ref.manoeuvre_begin, 0);
  ASSERT_LT(ref.manoeuvre_end + 40,
            static_cast<int>(std::lround(spec.duration_s / spec.controller.dt_s)))
      << "the run must end well after the turn";
  const RunResult r = runLoop(ref, spec);
  const RunMetrics& m = r.metrics;
  EXPECT_LE(m.all.lateral_max_m, kGcdcAccuracyM);
  EXPECT_GT(m.manoeuvre.samples, 0);
  EXPECT_EQ(m.qp_failures, 0);
  EXPECT_LE(m.speed_error_max_mps, 0.5);
  // A left turn steers left.
  double max_steer = 0.0;
  for (const auto& row : r.trace) max_steer = std::max(max_steer, row.u[kSteer]);
  EXPECT_GT(max_steer, 0.0);
  EXPECT_NEAR(r.trace.back().z[kPsi], std::numbers::pi / 2.0, 0.05);
}

TEST(ClosedLoopBicycle, FollowsASlowerVehicleAtTheSafeDistance) {
  RunSpec spec = bicycleSpec(40.0);
  spec.name = "follow_slower";
  ScriptedVehicle lead;
  lead.name = "lead";
  lead.x_m = 40.0;
  lead.speed_mps = 9.0;
  lead.length_m = 0.0;  // the thesis' point vehicle (eq. 3.28), as scenarios/follow_slower.yaml
  spec.vehicles.push_back(lead);
  const auto ref =
      makeReference(straightRoad(800.0), reference::SpeedProfile::constant(10.0), spec);
  const RunResult r = runLoop(ref, spec);
  const RunMetrics& m = r.metrics;
  EXPECT_EQ(m.safe_distance_violations, 0);
  ASSERT_TRUE(std::isfinite(m.min_gap_margin_m)) << "the lead vehicle must constrain us";
  EXPECT_GE(m.min_gap_margin_m, 0.0);
  EXPECT_EQ(m.qp_failures, 0);
  // Held back to the lead's speed.
  EXPECT_NEAR(r.trace.back().z[kVx], 9.0, 0.1);
  EXPECT_LE(m.all.lateral_max_m, kGcdcAccuracyM);
}

TEST(ClosedLoopBicycle, LaneChangeIntoTrafficKeepsTheSafeDistance) {
  RunSpec spec = bicycleSpec(30.0);
  spec.name = "lane_change_into_traffic";
  ScriptedVehicle other;
  other.name = "target_lane";
  other.x_m = 25.0;
  other.y_m = 3.5;
  other.speed_mps = 10.0;
  other.length_m = 0.0;  // the thesis' point vehicle, as scenarios/lane_change_into_traffic.yaml
  other.speed_changes.push_back({6.0, 9.0, 0.5});
  spec.vehicles.push_back(other);
  const auto ref = makeReference(reference::makeLaneChange(laneChange(400.0)),
                                 reference::SpeedProfile::constant(10.0), spec);
  const RunResult r = runLoop(ref, spec);
  const RunMetrics& m = r.metrics;
  EXPECT_EQ(m.safe_distance_violations, 0);
  ASSERT_TRUE(std::isfinite(m.min_gap_margin_m))
      << "the vehicle in the target lane must constrain us";
  EXPECT_GE(m.min_gap_margin_m, 0.0);
  EXPECT_EQ(m.qp_failures, 0);
  EXPECT_NEAR(r.trace.back().z[kY], 3.5, kGcdcAccuracyM);
}

TEST(ClosedLoopBicycle, RecoversFromAStartOffset) {
  RunSpec spec = bicycleSpec(20.0);
  spec.name = "offset_start";
  spec.initial_lateral_offset_m = 1.3;
  const auto ref =
      makeReference(straightRoad(300.0), reference::SpeedProfile::constant(10.0), spec);
  const RunResult r = runLoop(ref, spec);
  EXPECT_NEAR(r.trace.front().lateral_error_m, 1.3, 1e-12);  // starts where it was put
  EXPECT_NEAR(r.trace.front().longitudinal_error_m, 0.0, 1e-12);
  expectRecoveryTimeWithinPhysics(r, 1.3);
  EXPECT_EQ(r.metrics.qp_failures, 0);
}

TEST(ClosedLoopBicycle, RecoversFromAnOffsetToTheRight) {
  RunSpec spec = bicycleSpec(20.0);
  spec.initial_lateral_offset_m = -1.3;
  const auto ref =
      makeReference(straightRoad(300.0), reference::SpeedProfile::constant(10.0), spec);
  const RunResult r = runLoop(ref, spec);
  EXPECT_NEAR(r.trace.front().lateral_error_m, -1.3, 1e-12);
  expectRecoveryTimeWithinPhysics(r, -1.3);
  EXPECT_EQ(r.metrics.qp_failures, 0);
}

TEST(ClosedLoopBicycle, NoiseOfTenCentimetresStaysOnTheLane) {
  RunSpec spec = bicycleSpec(20.0);
  spec.name = "noise";
  spec.position_noise_std_m = 0.1;
  spec.estimator = EstimatorKind::kNone;  // the thesis: the controller sees the noisy positions
  spec.seed = 1;
  const auto ref =
      makeReference(straightRoad(400.0), reference::SpeedProfile::constant(10.0), spec);
  const RunResult r = runLoop(ref, spec);
  // A controller that followed the noisy positions exactly would have the noise itself as its
  // true lateral error: mean |e| = sigma sqrt(2 / pi) = 0.080 m for Gaussian noise. The closed
  // loop of a truck low-passes white noise sampled at 20 Hz, so a correct controller stays below
  // that; at it or above, the controller passes (or amplifies) the noise into the truck's path.
  const double follow_the_noise = spec.position_noise_std_m * std::sqrt(2.0 / std::numbers::pi);
  EXPECT_LT(r.metrics.all.lateral_mean_m, follow_the_noise);
  EXPECT_GT(r.metrics.all.lateral_max_m, 0.0);  // the noise does reach the controller
  EXPECT_EQ(r.metrics.qp_failures, 0);
}

// The loop of the estimator comparisons: 30 s on a straight road at 10 m/s with GNSS noise
// sigma = 0.5 m and seed 3, run with the estimator `first`, then with `second` on the same
// reference, seed and sensors.
struct EstimatorRuns {
  RunResult first, second;
};
EstimatorRuns runWithEstimators(const std::string& name, EstimatorKind first,
                                EstimatorKind second) {
  RunSpec spec = bicycleSpec(30.0);
  spec.name = name;
  spec.position_noise_std_m = 0.5;
  spec.seed = 3;
  const auto ref =
      makeReference(straightRoad(400.0), reference::SpeedProfile::constant(10.0), spec);
  EstimatorRuns runs;
  spec.estimator = first;
  runs.first = runLoop(ref, spec);
  spec.estimator = second;
  runs.second = runLoop(ref, spec);
  return runs;
}

TEST(ClosedLoopBicycle, TheEkfGivesTheControllerABetterStateThanTheRawPositions) {
  // The same seed, sigma = 0.5 m: the raw positions are off by sigma sqrt(2) = 0.71 m RMS; the
  // EKF, which fuses them with odometry and a biased gyro, must be closer to the truth, and the
  // truck closer to its lane.
  const auto [raw, ekf] = runWithEstimators("noise_ekf", EstimatorKind::kNone, EstimatorKind::kEkf);
  const auto& er = raw.metrics.estimation;
  const auto& ee = ekf.metrics.estimation;
  // Raw: the noise itself (the RMS of 600 samples of a 2-D Gaussian is sigma sqrt(2) within a
  // few per cent); heading and speeds are the truth.
  EXPECT_NEAR(er.position_rms_m, 0.5 * std::sqrt(2.0), 0.1);
  EXPECT_EQ(er.heading_rms_rad, 0.0);
  EXPECT_EQ(er.gnss_position.dim, 0);  // no EKF, no innovations
  EXPECT_LT(ee.position_rms_m, 0.5 * er.position_rms_m);
  EXPECT_GT(ee.heading_rms_rad, 0.0);  // estimated, not copied from the truth
  EXPECT_LT(ekf.metrics.all.lateral_mean_m, raw.metrics.all.lateral_mean_m);
  // 10 Hz over 30 s: 300 fixes, the first of which starts the filter.
  EXPECT_EQ(ee.gnss_position.accepted + ee.gnss_position.rejected, 299);
  EXPECT_TRUE(std::isfinite(ee.gnss_position.nisMean()));
  EXPECT_EQ(ekf.metrics.qp_failures, 0);
}

TEST(ClosedLoopBicycle, TheDynamicEkfIsNearerTheTruthThanTheKinematicOne) {
  // On the bicycle plant the dynamic EKF's process model is the plant's own: its heading (no
  // kinematic slip error) and yaw rate (a filtered state, not the decimated gyro) must be
  // nearer the truth than the kinematic EKF's, on the same seed and sensors.
  const auto [kin, dyn] =
      runWithEstimators("noise_ekf_dynamic", EstimatorKind::kEkf, EstimatorKind::kEkfDynamic);
  const auto& ek = kin.metrics.estimation;
  const auto& ed = dyn.metrics.estimation;
  EXPECT_LT(ed.heading_rms_rad, ek.heading_rms_rad);
  EXPECT_LT(ed.yaw_rate_rms_rad_s, ek.yaw_rate_rms_rad_s);
  EXPECT_EQ(ek.gyro.dim, 0);  // the kinematic filter takes the gyro as an input
  // 100 Hz over 30 s: 3000 gyro updates after the sample at t = 0 that starts the filter.
  EXPECT_EQ(ed.gyro.accepted + ed.gyro.rejected, 3000);
  EXPECT_TRUE(std::isfinite(ed.gyro.nisMean()));
  EXPECT_EQ(ed.gnss_position.accepted + ed.gnss_position.rejected, 299);
  EXPECT_EQ(dyn.metrics.qp_failures, 0);
}

TEST(ClosedLoopFourWheel, StraightRoadIsTrackedExactly) {
  RunSpec spec;
  spec.plant = PlantKind::kFourWheel;
  spec.duration_s = 10.0;
  spec.name = "straight_four_wheel";
  const auto ref =
      makeReference(straightRoad(300.0), reference::SpeedProfile::constant(10.0), spec);
  const RunResult r = runLoop(ref, spec);
  EXPECT_LE(r.metrics.all.lateral_max_m, 1e-3);
  EXPECT_LE(r.metrics.speed_error_max_mps, 0.05);
  EXPECT_EQ(r.metrics.qp_failures, 0);
}

TEST(Run, RejectsAReferenceShorterThanTheRun) {
  RunSpec spec = bicycleSpec(5.0);
  const auto ref =
      makeReference(straightRoad(200.0), reference::SpeedProfile::constant(10.0), spec);
  spec.duration_s = 10.0;
  EXPECT_THROW(run(truck(), ref, spec), std::invalid_argument);
}

TEST(Run, RejectsABadSpec) {
  RunSpec spec = bicycleSpec(5.0);
  const auto ref =
      makeReference(straightRoad(200.0), reference::SpeedProfile::constant(10.0), spec);
  spec.position_noise_std_m = -1.0;
  EXPECT_THROW(run(truck(), ref, spec), std::invalid_argument);
}

TEST(Run, ObserverSeesEveryControlStep) {
  RunSpec spec = bicycleSpec(1.0);
  const auto ref =
      makeReference(straightRoad(100.0), reference::SpeedProfile::constant(10.0), spec);
  std::vector<int> steps;
  int bad_sizes = 0;
  const RunResult r = run(truck(), ref, spec, [&](int k, const qp::QpProblem& p) {
    steps.push_back(k);
    if (p.numVariables() <= 0) ++bad_sizes;
  });
  ASSERT_EQ(steps.size(), r.trace.size());
  for (std::size_t k = 0; k < steps.size(); ++k) EXPECT_EQ(steps[k], static_cast<int>(k));
  EXPECT_EQ(bad_sizes, 0);
}

// ---------------------------------------------------------------------------------------------
// Determinism

// A run that exercises noise, another vehicle and a manoeuvre.
RunSpec determinismSpec(std::uint64_t seed, double noise) {
  RunSpec spec = bicycleSpec(12.0);
  spec.position_noise_std_m = noise;
  spec.seed = seed;
  ScriptedVehicle other;
  other.x_m = 25.0;
  other.y_m = 3.5;
  other.speed_mps = 10.0;
  other.speed_changes.push_back({6.0, 9.0, 0.5});
  spec.vehicles.push_back(other);
  return spec;
}

// Two runs of the determinism lane change (300 m lead-out at 10 m/s), with spec a and spec b
// on the reference built from a.
struct RunPair {
  RunResult a, b;
};
RunPair runDeterminismPair(const RunSpec& a, const RunSpec& b) {
  const auto ref = makeReference(reference::makeLaneChange(laneChange(300.0)),
                                 reference::SpeedProfile::constant(10.0), a);
  RunPair p;
  p.a = run(truck(), ref, a);
  p.b = run(truck(), ref, b);
  return p;
}

void expectSameRow(const TraceRow& a, const TraceRow& b, std::size_t i) {
  SCOPED_TRACE("row " + std::to_string(i));
  EXPECT_TRUE(sameBits(a.t_s, b.t_s));
  for (int k = 0; k < kNumStates; ++k) {
    EXPECT_TRUE(sameBits(a.z[k], b.z[k])) << "z[" << k << "]";
    EXPECT_TRUE(sameBits(a.z_ref[k], b.z_ref[k])) << "z_ref[" << k << "]";
  }
  for (int k = 0; k < kNumInputs; ++k) {
    EXPECT_TRUE(sameBits(a.u[k], b.u[k])) << "u[" << k << "]";
    EXPECT_TRUE(sameBits(a.u_ref[k], b.u_ref[k])) << "u_ref[" << k << "]";
  }
  EXPECT_TRUE(sameBits(a.lateral_error_m, b.lateral_error_m));
  EXPECT_TRUE(sameBits(a.longitudinal_error_m, b.longitudinal_error_m));
  EXPECT_TRUE(sameBits(a.lateral_accel_mps2, b.lateral_accel_mps2));
  EXPECT_TRUE(sameBits(a.long_accel_mps2, b.long_accel_mps2));
  EXPECT_TRUE(sameBits(a.gap_m, b.gap_m));
  EXPECT_TRUE(sameBits(a.d_safe_m, b.d_safe_m));
  EXPECT_EQ(a.qp_status, b.qp_status);
  EXPECT_EQ(a.qp_iterations, b.qp_iterations);
  EXPECT_EQ(a.fallback, b.fallback);
  EXPECT_EQ(a.gear, b.gear);
  EXPECT_EQ(a.in_manoeuvre, b.in_manoeuvre);
}

void expectSameErrors(const ErrorMetrics& a, const ErrorMetrics& b) {
  EXPECT_TRUE(sameBits(a.lateral_mean_m, b.lateral_mean_m));
  EXPECT_TRUE(sameBits(a.lateral_max_m, b.lateral_max_m));
  EXPECT_TRUE(sameBits(a.longitudinal_mean_m, b.longitudinal_mean_m));
  EXPECT_TRUE(sameBits(a.longitudinal_max_m, b.longitudinal_max_m));
  EXPECT_EQ(a.samples, b.samples);
}

TEST(Determinism, SameSpecAndSeedGiveIdenticalRuns) {
  const RunSpec spec = determinismSpec(7, 0.1);
  const auto [a, b] = runDeterminismPair(spec, spec);
  ASSERT_EQ(a.trace.size(), b.trace.size());
  for (std::size_t i = 0; i < a.trace.size(); ++i) expectSameRow(a.trace[i], b.trace[i], i);
  const RunMetrics &ma = a.metrics, &mb = b.metrics;
  expectSameErrors(ma.all, mb.all);
  expectSameErrors(ma.manoeuvre, mb.manoeuvre);
  EXPECT_TRUE(sameBits(ma.speed_error_max_mps, mb.speed_error_max_mps));
  EXPECT_TRUE(sameBits(ma.max_lateral_accel_mps2, mb.max_lateral_accel_mps2));
  EXPECT_TRUE(sameBits(ma.max_abs_long_accel_mps2, mb.max_abs_long_accel_mps2));
  EXPECT_TRUE(sameBits(ma.max_jerk_mps3, mb.max_jerk_mps3));
  EXPECT_TRUE(sameBits(ma.min_gap_m, mb.min_gap_m));
  EXPECT_TRUE(sameBits(ma.min_gap_margin_m, mb.min_gap_margin_m));
  EXPECT_EQ(ma.safe_distance_violations, mb.safe_distance_violations);
  EXPECT_TRUE(sameBits(ma.time_to_trajectory_s, mb.time_to_trajectory_s));
  EXPECT_EQ(ma.qp_failures, mb.qp_failures);
  EXPECT_EQ(ma.fallback_steps, mb.fallback_steps);
  EXPECT_EQ(ma.control_steps, mb.control_steps);
}

TEST(Determinism, DifferentSeedsGiveDifferentNoise) {
  const auto [a, b] = runDeterminismPair(determinismSpec(1, 0.1), determinismSpec(2, 0.1));
  ASSERT_EQ(a.trace.size(), b.trace.size());
  // The first command already sees different noisy positions; the true start is the same.
  EXPECT_TRUE(sameBits(a.trace.front().z[kX], b.trace.front().z[kX]));
  int differing = 0;
  for (std::size_t i = 0; i < a.trace.size(); ++i) {
    if (!sameBits(a.trace[i].u[kSteer], b.trace[i].u[kSteer])) ++differing;
  }
  EXPECT_GT(differing, static_cast<int>(a.trace.size()) / 2);
  EXPECT_FALSE(sameBits(a.metrics.all.lateral_mean_m, b.metrics.all.lateral_mean_m));
  EXPECT_FALSE(sameBits(a.trace.back().z[kY], b.trace.back().z[kY]));
}

TEST(Determinism, WithoutNoiseTheSeedDoesNotMatter) {
  const auto [a, b] = runDeterminismPair(determinismSpec(1, 0.0), determinismSpec(99, 0.0));
  ASSERT_EQ(a.trace.size(), b.trace.size());
  for (std::size_t i = 0; i < a.trace.size(); ++i) expectSameRow(a.trace[i], b.trace[i], i);
}

// Issue 11 item 5: the plant starts from the reference, moved and turned as the spec says, and a
// start no truck can have is named.
TEST(InitialState, IsTheReferenceMovedAndTurned) {
  const auto truck = vehicle::loadDefaultTruck();
  const reference::Trajectory ref =
      reference::makeTrajectory(reference::makeStraight(0.0, 0.0, 0.4, 100.0),
                                reference::SpeedProfile::constant(10.0), truck, {}, 1.0, 0);
  RunSpec spec;
  spec.initial_lateral_offset_m = 1.5;
  spec.initial_heading_error_rad = 30.0 * std::numbers::pi / 180.0;
  const State z0 = initialState(ref, spec);
  // 1.5 m to the left of a path heading 0.4 rad: (-1.5 sin 0.4, 1.5 cos 0.4).
  EXPECT_NEAR(z0[kX], -1.5 * std::sin(0.4), 1e-12);
  EXPECT_NEAR(z0[kY], 1.5 * std::cos(0.4), 1e-12);
  EXPECT_NEAR(z0[kPsi], 0.4 + std::numbers::pi / 6.0, 1e-12);
  EXPECT_EQ(z0[kVx], 10.0);
  EXPECT_EQ(initialStateProblem(z0, truck, 0.7), "");
}

TEST(InitialState, UnphysicalStartsAreNamed) {
  const auto truck = vehicle::loadDefaultTruck();
  State z = State::Zero();
  z[kVx] = 10.0;
  EXPECT_EQ(initialStateProblem(z, truck, 0.7), "");
  State kink = z;
  kink[kVy] = -14.9;  // what a road with a kink at its start gave (issue 11)
  EXPECT_NE(initialStateProblem(kink, truck, 0.7).find("v_y = -14.9"), std::string::npos);
  // tan(15 deg) * 10 = 2.68 m/s side velocity is the bound.
  State slip = z;
  slip[kVy] = 2.6;
  EXPECT_EQ(initialStateProblem(slip, truck, 0.7), "");
  slip[kVy] = 2.7;
  EXPECT_NE(initialStateProblem(slip, truck, 0.7), "");
  State spin = z;
  const double r_max = 1.5 * 10.0 * std::tan(0.7) / truck.chassis.wheelbase() + 0.05;
  spin[kYawRate] = 0.99 * r_max;
  EXPECT_EQ(initialStateProblem(spin, truck, 0.7), "");
  spin[kYawRate] = 1.01 * r_max;
  EXPECT_NE(initialStateProblem(spin, truck, 0.7).find("yaw rate"), std::string::npos);
  State nan = z;
  nan[kX] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(initialStateProblem(nan, truck, 0.7).find("not finite"), std::string::npos);
  State back = z;
  back[kVx] = -0.5;
  EXPECT_NE(initialStateProblem(back, truck, 0.7).find("v_x"), std::string::npos);
}

}  // namespace
}  // namespace truckmpc::sim

TEST(RunSpecValidation, MessageCarriesTheOffendingValue) {
  // Before the shared validation helper the run settings' messages left the value out.
  truckmpc::sim::RunSpec s;
  s.position_noise_std_m = 12.5;
  try {
    s.validate();
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'position_noise_std_m' = 12.5"), std::string::npos)
        << e.what();
  }
}
