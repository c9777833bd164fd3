// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// Safety in traffic (issue 10): footprint overlap against closed-form geometry, the plants never
// reversing under a brake, a run that must collide ending at the closed-form time, vehicles that
// follow a road (a circular arc: closed-form radius), braking distance v^2 / 2a, stop-and-go
// timing, a cut-in at its stated gap, and the reference re-anchored after being held back.

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <numbers>
#include <vector>

#include "sim/detail/plants.hpp"
#include "sim/detail/safety.hpp"
#include "truckmpc/reference/scenarios.hpp"
#include "truckmpc/reference/speed_profile.hpp"
#include "truckmpc/reference/trajectory.hpp"
#include "truckmpc/sim/simulator.hpp"
#include "truckmpc/vehicle/vehicle_file.hpp"

namespace truckmpc::sim {
namespace {

using detail::overlaps;
using detail::Rect;
constexpr double kPiD = std::numbers::pi;

Rect rect(double x, double y, double heading, double length, double width) {
  Rect r;
  r.centre = Eigen::Vector2d(x, y);
  r.heading_rad = heading;
  r.length_m = length;
  r.width_m = width;
  return r;
}

// ---------------------------------------------------------------------------------------------
// Separating-axis test against closed-form geometry.

TEST(Overlap, AxisAlignedSeparatedTouchingAndOverlapping) {
  const Rect a = rect(0.0, 0.0, 0.0, 4.0, 2.0);  // x in [-2, 2], y in [-1, 1]
  // Along x: the other's rear edge at 2 + gap.
  for (double gap : {1.0, 1e-3, 1e-9}) {
    EXPECT_FALSE(overlaps(a, rect(2.0 + gap + 1.5, 0.0, 0.0, 3.0, 2.0))) << gap;
    EXPECT_TRUE(overlaps(a, rect(2.0 - gap + 1.5, 0.0, 0.0, 3.0, 2.0))) << gap;
  }
  EXPECT_TRUE(overlaps(a, rect(3.5, 0.0, 0.0, 3.0, 2.0)));  // touching edges count
  // Across y: side by side with a 0.5 m gap, and overlapping by 0.1 m.
  EXPECT_FALSE(overlaps(a, rect(0.0, 1.0 + 0.5 + 1.0, 0.0, 4.0, 2.0)));
  EXPECT_TRUE(overlaps(a, rect(0.0, 1.0 - 0.1 + 1.0, 0.0, 4.0, 2.0)));
  // Symmetric in its arguments.
  EXPECT_FALSE(overlaps(rect(0.0, 2.5, 0.0, 4.0, 2.0), a));
}

TEST(Overlap, RotatedFortyFiveDegreesCornerToEdge) {
  // A 2 x 2 square turned by 45 degrees has its corner at x = sqrt(2); an axis-aligned box whose
  // left edge is at sqrt(2) +- d is hit by that corner or not.
  const double c = std::sqrt(2.0);
  const Rect diamond = rect(0.0, 0.0, kPiD / 4.0, 2.0, 2.0);
  for (double d : {0.1, 1e-6}) {
    EXPECT_FALSE(overlaps(diamond, rect(c + d + 1.0, 0.0, 0.0, 2.0, 4.0))) << d;
    EXPECT_TRUE(overlaps(diamond, rect(c - d + 1.0, 0.0, 0.0, 2.0, 4.0))) << d;
  }
  // Corner to corner along the diagonal: the box's corner (1, 1) away from the origin... the
  // diamond's corner direction (1, 0) is not the box's; separation along the box's own axis y:
  // box centred at (0, sqrt(2) + 1 + d) with half height 1.
  EXPECT_FALSE(overlaps(diamond, rect(0.0, c + 1.0 + 0.01, 0.0, 2.0, 2.0)));
  EXPECT_TRUE(overlaps(diamond, rect(0.0, c + 1.0 - 0.01, 0.0, 2.0, 2.0)));
}

TEST(Overlap, SeparatedOnlyAlongAnAxisOfTheRotatedRectangle) {
  // Two parallel thin rectangles on the 45-degree diagonal, 0.5 m apart across it: their
  // axis-aligned bounding boxes overlap, but the normal of their long side separates them.
  const double h = kPiD / 4.0;
  const Eigen::Vector2d n(-std::sin(h), std::cos(h));
  const Rect a = rect(0.0, 0.0, h, 10.0, 1.0);
  const Eigen::Vector2d far = 1.5 * n, near = 0.9 * n;
  EXPECT_FALSE(overlaps(a, rect(far.x(), far.y(), h, 10.0, 1.0)));   // 0.5 m between them
  EXPECT_TRUE(overlaps(a, rect(near.x(), near.y(), h, 10.0, 1.0)));  // 0.1 m overlap
}

TEST(TruckBody, FromTheVehicleFileOrTheDefaultOverhangs) {
  vehicle::ChassisParams c;
  c.lf_m = 2.0;
  c.lr_m = 3.0;
  c.width_m = 2.5;
  detail::TruckBody b = detail::truckBody(c);  // no length: 1 m beyond each axle
  EXPECT_DOUBLE_EQ(b.front_m, 3.0);
  EXPECT_DOUBLE_EQ(b.rear_m, 4.0);
  c.length_m = 9.5;
  c.front_overhang_m = 1.45;
  b = detail::truckBody(c);
  EXPECT_DOUBLE_EQ(b.front_m, 3.45);
  EXPECT_DOUBLE_EQ(b.rear_m, 9.5 - 3.45);
  // The footprint's centre lies (front - rear) / 2 ahead of the CoG, along the heading.
  State z = State::Zero();
  z[kX] = 1.0;
  z[kPsi] = kPiD / 2.0;
  const Rect r = detail::truckRect(z, b);
  EXPECT_NEAR(r.centre.x(), 1.0, 1e-12);
  EXPECT_NEAR(r.centre.y(), 0.5 * (3.45 - 6.05), 1e-12);
  EXPECT_DOUBLE_EQ(r.length_m, 9.5);
}

TEST(BumperGap, AlongOurHeadingToVehiclesInOurCorridor) {
  detail::TruckBody b{3.0, 4.0, 2.5};
  for (double psi : {0.0, 0.5}) {
    State z = State::Zero();
    z[kPsi] = psi;
    const double c = std::cos(psi), s = std::sin(psi);
    // Centre 23 m ahead, 4 m long, aligned: rear bumper at 21 m, our front at 3 m: 18 m.
    const Rect ahead = rect(23.0 * c, 23.0 * s, psi, 4.0, 1.8);
    EXPECT_NEAR(detail::bumperGapAhead(z, b, ahead, 1.75), 18.0, 1e-9) << psi;
    // 3 m to the side: its near edge 2.1 m off our axis, outside a 1.75 m corridor.
    const Rect beside = rect(23.0 * c - 3.0 * s, 23.0 * s + 3.0 * c, psi, 4.0, 1.8);
    EXPECT_TRUE(std::isnan(detail::bumperGapAhead(z, b, beside, 1.75))) << psi;
    // Behind us: not ahead.
    const Rect behind = rect(-20.0 * c, -20.0 * s, psi, 4.0, 1.8);
    EXPECT_TRUE(std::isnan(detail::bumperGapAhead(z, b, behind, 1.75))) << psi;
  }
}

// ---------------------------------------------------------------------------------------------
// The plants under a braking command: at rest, held; never backwards.

const vehicle::VehicleParams& truck() {
  static const vehicle::VehicleParams p = vehicle::loadDefaultTruck();
  return p;
}

void expectBrakeHoldsAtRest(PlantKind kind) {
  RunSpec spec;
  spec.plant = kind;
  const auto plant = detail::makePlant(truck(), spec);
  State z0 = State::Zero();
  z0[kVx] = 1.0;
  plant->reset(z0);
  double lat = 0.0, lon = 0.0, v_min = 1.0;
  const Input u(-2.0, 0.0);
  for (int k = 0; k < 100; ++k) {  // 5 s of 50 ms periods
    plant->advance(u, 0.05, lat, lon, [&](double) {
      v_min = std::min(v_min, plant->state()[kVx]);
      return false;
    });
  }
  EXPECT_GE(v_min, 0.0) << toString(kind);
  EXPECT_EQ(plant->state()[kVx], 0.0) << toString(kind);
}

TEST(PlantBrake, BicycleStopsAtExactlyZeroAndNeverReverses) {
  expectBrakeHoldsAtRest(PlantKind::kBicycle);
}

TEST(PlantBrake, FourWheelStopsAtExactlyZeroAndNeverReverses) {
  expectBrakeHoldsAtRest(PlantKind::kFourWheel);
}

// ---------------------------------------------------------------------------------------------
// Closed loops.

reference::Trajectory makeReference(const reference::Path& path, double v, const RunSpec& spec) {
  reference::ReferenceOptions ro;
  ro.dt_s = spec.controller.dt_s;
  ro.steering = reference::SteeringReference::kDynamicSteadyState;
  return reference::makeTrajectory(path, reference::SpeedProfile::constant(v),
                                   predictionParams(truck(), spec.plant, spec.prediction_tyres), ro,
                                   spec.duration_s, spec.controller.horizon);
}

TEST(Collision, AStoppedVehicleIgnoredByTheControllerIsHitAtTheClosedFormTime) {
  RunSpec spec;
  spec.plant = PlantKind::kBicycle;
  spec.duration_s = 10.0;
  spec.controller.max_vehicles = 0;  // the controller does not see it
  ScriptedVehicle parked;
  parked.x_m = 60.0;
  parked.speed_mps = 0.0;
  parked.length_m = 4.0;
  spec.vehicles.push_back(parked);
  const auto ref = makeReference(reference::makeStraight(0.0, 0.0, 0.0, 400.0), 10.0, spec);
  const RunResult r = run(truck(), ref, spec);
  // Our front bumper (l_f + 1 m: the thesis truck's file gives no length) meets its rear
  // bumper (58 m) driving at the reference's 10 m/s.
  const double front = truck().chassis.lf_m + detail::kDefaultOverhangM;
  const double t_hit = (60.0 - 2.0 - front) / 10.0;
  EXPECT_EQ(r.end, RunEnd::kCollision);
  EXPECT_EQ(r.metrics.collisions, 1);
  EXPECT_NEAR(r.metrics.first_collision_s, t_hit, spec.bicycle_dt_s + 1e-9);
  // The run ends there: the control step of the collision is the last row.
  EXPECT_EQ(static_cast<int>(r.trace.size()),
            static_cast<int>(std::floor(r.metrics.first_collision_s / spec.controller.dt_s)) + 1);
  EXPECT_NEAR(r.metrics.min_bumper_gap_m, 0.0, 10.0 * spec.bicycle_dt_s);
  EXPECT_LE(r.metrics.min_time_to_collision_s, spec.bicycle_dt_s + 1e-9);
  EXPECT_NEAR(r.metrics.min_speed_mps, 10.0, 1e-6);
}

TEST(Collision, NoVehicleNoCollisionAndTheFullDuration) {
  RunSpec spec;
  spec.plant = PlantKind::kBicycle;
  spec.duration_s = 3.0;
  const auto ref = makeReference(reference::makeStraight(0.0, 0.0, 0.0, 100.0), 10.0, spec);
  const RunResult r = run(truck(), ref, spec);
  EXPECT_EQ(r.end, RunEnd::kCompleted);
  EXPECT_EQ(r.metrics.collisions, 0);
  EXPECT_TRUE(std::isnan(r.metrics.first_collision_s));
  EXPECT_TRUE(std::isnan(r.metrics.min_bumper_gap_m));
  EXPECT_EQ(static_cast<int>(r.trace.size()), 60);
  // Without vehicles the reference keeps its time index: row k tracks sample k.
  for (std::size_t k = 0; k < r.trace.size(); ++k)
    ASSERT_EQ(r.trace[k].z_ref, ref.z[k]) << "row " << k;
}

// ---------------------------------------------------------------------------------------------
// Vehicles along a road.

// A circle of radius R about (0, R), counter-clockwise from the origin, in eight cubic pieces
// (the standard k = 4/3 tan(theta / 4) Bezier arcs: radial error ~ 4e-6 R for 45 degrees).
reference::Path circle(double R) {
  std::vector<reference::CubicCurve> pieces;
  const int n = 8;
  const double th = 2.0 * kPiD / n, k = 4.0 / 3.0 * std::tan(th / 4.0);
  for (int i = 0; i < n; ++i) {
    const double a0 = -kPiD / 2.0 + i * th, a1 = a0 + th;
    const Eigen::Vector2d c(0.0, R);
    const Eigen::Vector2d p0 = c + R * Eigen::Vector2d(std::cos(a0), std::sin(a0));
    const Eigen::Vector2d p3 = c + R * Eigen::Vector2d(std::cos(a1), std::sin(a1));
    const Eigen::Vector2d p1 = p0 + k * R * Eigen::Vector2d(-std::sin(a0), std::cos(a0));
    const Eigen::Vector2d p2 = p3 - k * R * Eigen::Vector2d(-std::sin(a1), std::cos(a1));
    reference::CubicCurve q;  // power form of the Bezier P0..P3
    q.c0 = p0;
    q.c1 = 3.0 * (p1 - p0);
    q.c2 = 3.0 * (p0 - 2.0 * p1 + p2);
    q.c3 = p3 - p0 + 3.0 * (p1 - p2);
    pieces.push_back(q);
  }
  return reference::Path(pieces);
}

TEST(RoadVehicle, StaysAtItsLaneOffsetOnACircularArc) {
  const double R = 100.0;
  ScriptedVehicle v;
  v.road = std::make_shared<const reference::Path>(circle(R));
  v.s_m = 10.0;
  v.lane_offset_m = 3.5;  // to the left: inside the left-hand circle
  v.speed_mps = 8.0;
  for (double t : {0.0, 5.0, 20.0, 47.3}) {
    const VehiclePose p = poseAt(v, t);
    EXPECT_NEAR(std::hypot(p.x_m, p.y_m - R), R - 3.5, 2e-3) << "t = " << t;
    // Heading: the tangent of the circle at that point (counter-clockwise).
    const double phi = std::atan2(p.y_m - R, p.x_m);
    EXPECT_NEAR(std::remainder(p.heading_rad - (phi + kPiD / 2.0), 2.0 * kPiD), 0.0, 1e-3)
        << "t = " << t;
    // The centre line's arc length advances at speed_mps; the lane 3.5 m inside moves slower
    // by (1 - kappa d) = (R - 3.5) / R.
    EXPECT_NEAR(p.speed_mps, 8.0 * (R - 3.5) / R, 1e-3) << "t = " << t;
    EXPECT_NEAR(progressAt(v, t).s_m, 10.0 + 8.0 * t, 1e-9) << "t = " << t;
  }
}

TEST(RoadVehicle, BrakingDistanceIsVSquaredOverTwoA) {
  ScriptedVehicle v;
  v.road = std::make_shared<const reference::Path>(reference::makeStraight(0.0, 0.0, 0.0, 500.0));
  v.s_m = 30.0;
  v.speed_mps = 10.0;
  v.speed_changes.push_back({2.0, 0.0, 4.0});
  EXPECT_NEAR(progressAt(v, 2.0).s_m, 50.0, 1e-12);
  EXPECT_NEAR(progressAt(v, 100.0).s_m - progressAt(v, 2.0).s_m, 100.0 / (2.0 * 4.0), 1e-12);
  EXPECT_NEAR(progressAt(v, 4.5).speed_mps, 0.0, 1e-12);  // stopped at 2 + 10/4 s
  EXPECT_NEAR(progressAt(v, 3.0).speed_mps, 6.0, 1e-12);
  EXPECT_EQ(poseAt(v, 50.0).speed_mps, 0.0);
}

TEST(RoadVehicle, StopAndGoCycleTiming) {
  ScriptedVehicle v;
  v.road = std::make_shared<const reference::Path>(reference::makeStraight(0.0, 0.0, 0.0, 2000.0));
  v.speed_mps = 10.0;
  StopAndGo g;
  g.t_s = 10.0;
  g.cycles = 3;
  g.decel_mps2 = 2.0;
  g.stop_s = 5.0;
  g.accel_mps2 = 1.0;
  g.speed_mps = 10.0;
  g.cruise_s = 10.0;
  v.stop_and_go.push_back(g);
  // A cycle: 5 s braking, 5 s at rest, 10 s accelerating, 10 s cruising = 30 s.
  for (int c = 0; c < 3; ++c) {
    const double t0 = 10.0 + 30.0 * c;
    SCOPED_TRACE("cycle " + std::to_string(c));
    EXPECT_NEAR(progressAt(v, t0 + 2.5).speed_mps, 5.0, 1e-12);
    EXPECT_NEAR(progressAt(v, t0 + 5.0).speed_mps, 0.0, 1e-12);
    EXPECT_NEAR(progressAt(v, t0 + 9.99).speed_mps, 0.0, 1e-12);
    EXPECT_NEAR(progressAt(v, t0 + 15.0).speed_mps, 5.0, 1e-12);
    EXPECT_NEAR(progressAt(v, t0 + 25.0).speed_mps, 10.0, 1e-12);
    // Distance per cycle: 25 m braking + 50 m accelerating + 100 m cruising.
    EXPECT_NEAR(progressAt(v, t0 + 30.0).s_m - progressAt(v, t0).s_m, 175.0, 1e-9);
  }
  EXPECT_NEAR(progressAt(v, 200.0).speed_mps, 10.0, 1e-12);  // after the cycles
}

TEST(RoadVehicle, CutInAppearsAtTheStatedGapInTheClosedLoop) {
  RunSpec spec;
  spec.plant = PlantKind::kBicycle;
  spec.duration_s = 6.0;
  const auto ref = makeReference(reference::makeStraight(0.0, 0.0, 0.0, 300.0), 10.0, spec);
  ScriptedVehicle v;
  v.road = std::make_shared<const reference::Path>(ref.path);
  v.s_m = 200.0;  // far ahead until it is placed
  v.speed_mps = 10.0;
  CutIn c;
  c.t_s = 2.0;
  c.gap_m = 15.0;
  c.relative_speed_mps = 1.0;  // pulling away: the smallest gap is the one it appears at
  c.duration_s = 1.0;
  c.lane_offset_m = 0.0;  // already in our lane: no turned footprint shortening the gap
  v.cut_in = c;
  spec.vehicles.push_back(v);
  const RunResult r = run(truck(), ref, spec);
  EXPECT_EQ(r.metrics.collisions, 0);
  // Measured at the first plant step h after the trigger: it pulled away by 1 m/s x h, plus what
  // our braking for it adds within h (at most 1/2 g h^2: no truck brakes harder than 1 g).
  const double h = spec.bicycle_dt_s;
  EXPECT_GE(r.metrics.min_bumper_gap_m, 15.0 - 1e-9);
  EXPECT_LE(r.metrics.min_bumper_gap_m, 15.0 + 1.0 * h + 0.5 * 9.81 * h * h + 1e-9);

  // From the adjacent lane: triggerCutIn puts its centre gap + length / 2 ahead of our bumper at
  // our speed + the relative speed, and moves it into our lane over duration_s.
  ScriptedVehicle w = v;
  w.s_m = 0.0;
  w.lane_offset_m = 3.5;
  w.cut_in->lane_offset_m = 0.0;
  EXPECT_NEAR(poseAt(w, 2.0).y_m, 3.5, 1e-12);
  triggerCutIn(w, 2.0, 100.0, 10.0);
  const ScriptProgress p = progressAt(w, 2.0);
  EXPECT_NEAR(p.s_m, 100.0 + 15.0 + 0.5 * w.length_m, 1e-12);
  EXPECT_NEAR(p.speed_mps, 11.0, 1e-12);
  EXPECT_NEAR(poseAt(w, 2.0).y_m, 3.5, 1e-12);
  EXPECT_NEAR(poseAt(w, 2.5).y_m, 1.75, 1e-12);  // half-way along the cosine profile
  EXPECT_NEAR(poseAt(w, 3.0).y_m, 0.0, 1e-12);   // in our lane once its move is over
  EXPECT_NEAR(poseAt(w, 3.0).x_m, 100.0 + 15.0 + 0.5 * w.length_m + 11.0, 1e-9);
}

// ---------------------------------------------------------------------------------------------
// The reference after being held back.

// A lead at 9 m/s holds us back, then leaves our lane after 20 s; the profile is 10 m/s.
RunResult leadLeavesTheLane(bool retime) {
  RunSpec spec;
  spec.plant = PlantKind::kBicycle;
  spec.duration_s = 45.0;
  spec.retime_behind_vehicle = retime;
  ScriptedVehicle lead;
  lead.x_m = 25.0;
  lead.speed_mps = 9.0;
  lead.length_m = 4.5;
  lead.lane_shifts.push_back({20.0, 3.5, 4.0});
  spec.vehicles.push_back(lead);
  const auto ref = makeReference(reference::makeStraight(0.0, 0.0, 0.0, 800.0), 10.0, spec);
  return run(truck(), ref, spec);
}

TEST(Reanchoring, NoCatchUpOverspeedAfterTheLeadLeavesTheLane) {
  const RunResult r = leadLeavesTheLane(true);
  EXPECT_EQ(r.metrics.collisions, 0);
  double v_held = 0.0, v_after = 0.0;
  for (const auto& row : r.trace) {
    if (row.t_s >= 15.0 && row.t_s < 20.0) v_held = std::max(v_held, row.z[kVx]);
    if (row.t_s >= 20.0) v_after = std::max(v_after, row.z[kVx]);
  }
  EXPECT_LE(v_held, 9.0 + 0.1) << "held back to the lead's speed";
  EXPECT_LE(v_after, 10.0 + 0.1) << "no catch-up above the 10 m/s profile";
  EXPECT_NEAR(r.trace.back().z[kVx], 10.0, 0.1) << "back at the profile's speed";
  // The thesis' fixed timing (no re-timing) catches up above the profile: the test can fail.
  const RunResult fixed = leadLeavesTheLane(false);
  double v_fixed = 0.0;
  for (const auto& row : fixed.trace)
    if (row.t_s >= 20.0) v_fixed = std::max(v_fixed, row.z[kVx]);
  EXPECT_GT(v_fixed, 10.0 + 0.1);
}

}  // namespace
}  // namespace truckmpc::sim
