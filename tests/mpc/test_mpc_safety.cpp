// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// The safety layer (docs/controller.md, "Safety in traffic"): emergency braking only when needed,
// the braking-distance terminal set against its closed form, the exact penalty against the
// thesis' hard formulation, no reversing, standstill hold and drive-off, and the fallback that
// never accelerates.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "mpc/detail/mpc_stages.hpp"
#include "truckmpc/mpc/mpc_controller.hpp"
#include "truckmpc/vehicle/bicycle_model.hpp"
#include "truckmpc/vehicle/vehicle_file.hpp"

namespace truckmpc::mpc {
namespace {

constexpr double kDt = 0.05;

// A straight road along X at speed_mps, anchored at the truck's position x0 (the reference the
// simulator re-anchors after a slow-down): z_ref,i = (x0 + v i T_s, 0, 0, v, 0, 0).
struct Window {
  std::vector<State> z;
  std::vector<Input> u;
  Window(int horizon, double x0, double speed_mps) : z(horizon + 1), u(horizon + 1, Input::Zero()) {
    for (int i = 0; i <= horizon; ++i) z[i] << x0 + speed_mps * kDt * i, 0, 0, speed_mps, 0, 0;
  }
  MpcInput input(const State& z0, const Input& u_prev, std::span<const OtherVehicle> v) const {
    MpcInput in;
    in.z0 = z0;
    in.z_ref = z;
    in.u_ref = u;
    in.u_prev = u_prev;
    in.vehicles = v;
    return in;
  }
};

// The bicycle model as the plant, with brakes that hold it at rest (a brake cannot drive a vehicle
// backwards).
State plantStep(const vehicle::BicycleModel& m, const State& z, const Input& u) {
  State next = m.step(z, u, kDt);
  if (next[kVx] < 0.0 && u[kAccel] <= 0.0) next[kVx] = 0.0;
  return next;
}

State startAt(double speed_mps) {
  State z = State::Zero();
  z[kVx] = speed_mps;
  return z;
}

// The settings with centre-to-centre gaps (gap_between_bumpers off): the tests below place the
// vehicles by their distance to our CoG, as the thesis' eq. 3.28.
MpcSettings centreGaps() {
  MpcSettings s;
  s.gap_between_bumpers = false;
  return s;
}

// Safe distance d_safe = max(d_min, h v + r) of the settings, centre to centre.
double safeDistance(const MpcSettings& s, double v) {
  return std::max(s.min_distance_m, s.headway_s * v + s.standstill_distance_m);
}

TEST(MpcSafety, BrakingDistanceClosedForms) {
  using detail::brakingDistance;
  using detail::brakingSpeed;
  EXPECT_DOUBLE_EQ(brakingDistance(10.0, 4.0, 1.0), 10.0 - 2.0);
  EXPECT_DOUBLE_EQ(brakingDistance(10.0, 4.0, 100.0), 100.0 / 8.0);  // stopped: v^2 / 2a
  EXPECT_DOUBLE_EQ(brakingDistance(10.0, 0.0, 3.0), 30.0);
  EXPECT_DOUBLE_EQ(brakingSpeed(10.0, 4.0, 1.0), 6.0);
  EXPECT_DOUBLE_EQ(brakingSpeed(10.0, 4.0, 3.0), 0.0);
}

// requiredDecel: v^2 / (2 (gap - collision_gap + v_P^2 / 2 a_P)), the braking that stops us
// behind a lead that brakes at a_P now.
TEST(MpcSafety, RequiredDecelerationIsTheStoppingDistanceBalance) {
  MpcSettings s = centreGaps();
  const detail::Footprint own{1.275, 0.0, 0.0};
  OtherVehicle lead;
  lead.x_m = 30.0;
  lead.speed_mps = 6.0;
  const Window w(s.horizon, 0.0, 10.0);
  const MpcInput in = w.input(startAt(15.0), Input::Zero(), std::span(&lead, 1));
  const double room = 30.0 - s.collision_gap_m + 36.0 / (2.0 * s.lead_brake_decel_mps2);
  EXPECT_NEAR(detail::requiredDecel(s, in, own), 225.0 / (2.0 * room), 1e-12);
  lead.y_m = 5.0;  // in the next lane: nothing required
  EXPECT_EQ(detail::requiredDecel(s, in, own), 0.0);
}

// Away from any constraint, the safety layer changes nothing: the same command as the thesis'
// hard formulation (exact penalties whose slacks are zero), within the solver's tolerance.
TEST(MpcSafety, ExactPenaltyEqualsTheHardFormulationWhenFeasible) {
  const auto params = vehicle::loadDefaultTruck();
  MpcSettings s = centreGaps();
  s.gap_reference = false;  // both ride on the safe distance: the formulations are compared there
  MpcController layered(params, s);
  s.emergency_braking = false;
  MpcController thesis(params, s);
  OtherVehicle lead;
  lead.x_m = 22.0;  // 2 m beyond d_min = 20 m, 1 m/s slower: the safe distance binds
  lead.speed_mps = 9.0;
  const Window w(s.horizon, 0.0, 10.0);
  const MpcInput in = w.input(startAt(10.0), Input::Zero(), std::span(&lead, 1));
  const auto& a = layered.step(in);
  const auto& b = thesis.step(in);
  ASSERT_EQ(a.status, MpcStatus::kOptimal);
  ASSERT_EQ(b.status, MpcStatus::kOptimal);
  ASSERT_TRUE(b.distance_constraint_binding);
  EXPECT_NEAR(a.safe_distance_slack, 0.0, 1e-7);
  EXPECT_NEAR(a.safety_slack, 0.0, 1e-7);
  for (int i = 0; i < s.horizon; ++i) {
    EXPECT_NEAR(a.u_pred[i][kAccel], b.u_pred[i][kAccel], 1e-6) << i;
    EXPECT_NEAR(a.u_pred[i][kSteer], b.u_pred[i][kSteer], 1e-6) << i;
  }
  EXPECT_FALSE(a.emergency_braking);
}

// The plan's end satisfies the braking set it was given, evaluated in closed form on the plan
// itself: our stopping distance from v_H (jerk-limited ramp from a_max plus v^2 / 2 a_b) fits in
// the gap to a lead that brakes at a_P from now, plus its own stopping distance, minus the
// collision gap.
TEST(MpcSafety, PlanEndsInTheBrakingSet) {
  const auto params = vehicle::loadDefaultTruck();
  MpcSettings s = centreGaps();
  MpcController mpc(params, s);
  for (const double gap0 : {18.0, 25.0, 35.0}) {
    for (const double v_lead : {0.0, 5.0, 10.0}) {
      OtherVehicle lead;
      lead.x_m = gap0;
      lead.speed_mps = v_lead;
      const Window w(s.horizon, 0.0, 12.0);
      mpc.reset();
      const auto& r = mpc.step(w.input(startAt(12.0), Input::Zero(), std::span(&lead, 1)));
      ASSERT_EQ(r.status, MpcStatus::kOptimal) << gap0 << " " << v_lead;
      if (r.safety_slack > 1e-6) continue;  // the set could not be reached: no claim
      const double th = s.horizon * kDt, ab = s.emergency_decel_mps2, ap = s.lead_brake_decel_mps2;
      const double v_h = r.z_pred[s.horizon][kVx];
      // The jerk-limited ramp from up to a_max to -a_b: (a_max + a_b)^2 / (2 J a_b) (review 10; the
      // half ramp (a_max + a_b) / (2 J) holds from a = 0 only). a_b = a_P here.
      const double tau =
          (s.accel_max_mps2 + ab) * (s.accel_max_mps2 + ab) / (2.0 * s.jerk_max_mps3 * ab);
      const double lead_x = gap0 + detail::brakingDistance(v_lead, ap, th);
      const double v_p = detail::brakingSpeed(v_lead, ap, th);
      const double stop = v_h * tau + v_h * v_h / (2.0 * ab);
      EXPECT_LE(stop, lead_x - r.z_pred[s.horizon][kX] - s.collision_gap_m +
                          v_p * v_p / (2.0 * ap) + 1e-6)
          << "gap0 " << gap0 << " v_lead " << v_lead;
      for (const auto& z : r.z_pred) EXPECT_GE(z[kVx], -1e-6);  // never reversing
    }
  }
}

// A lead at the safe distance brakes from 10 m/s to standstill at 4 m/s^2 (GCDC's emergency
// deceleration): the truck brakes as soon as the prediction needs it, never harder than the
// emergency limit, stops behind it without a collision, with the gap never below r_safe, never
// reverses and never falls back.
TEST(MpcSafety, LeadEmergencyBrakeClosedLoop) {
  const auto params = vehicle::loadDefaultTruck();
  const vehicle::BicycleModel plant(params);
  MpcSettings s = centreGaps();
  MpcController mpc(params, s);
  State z = startAt(10.0);
  Input u_prev = Input::Zero();
  OtherVehicle lead;
  lead.x_m = safeDistance(s, 10.0);
  lead.speed_mps = 10.0;
  double min_gap = 1e9, min_v = 1e9, max_decel = 0.0;
  int emergency = 0, fallbacks = 0;
  for (int k = 0; k < 400; ++k) {
    const double t = k * kDt;
    const bool braking = t >= 2.0 && lead.speed_mps > 0.0;
    lead.accel_mps2 = braking ? -4.0 : 0.0;
    const Window w(s.horizon, z[kX], 10.0);
    const auto& r = mpc.step(w.input(z, u_prev, std::span(&lead, 1)));
    fallbacks += r.status != MpcStatus::kOptimal;
    emergency += r.emergency_braking;
    max_decel = std::max(max_decel, -r.u[kAccel]);
    z = plantStep(plant, z, r.u);
    u_prev = r.u;
    const double v0 = lead.speed_mps;
    lead.speed_mps = braking ? std::max(v0 - 4.0 * kDt, 0.0) : v0;
    lead.x_m += 0.5 * (v0 + lead.speed_mps) * kDt;
    min_gap = std::min(min_gap, lead.x_m - z[kX]);
    min_v = std::min(min_v, z[kVx]);
  }
  EXPECT_EQ(fallbacks, 0);
  EXPECT_GT(emergency, 0);                              // it had to brake beyond comfort
  EXPECT_LE(max_decel, s.emergency_decel_mps2 + 1e-9);  // and never beyond the limit
  EXPECT_GE(min_gap, s.standstill_distance_m);          // r_safe held
  EXPECT_GE(min_v, 0.0);                                // never reversed
  EXPECT_LT(z[kVx], 0.05);                              // at rest behind it
}

// Stopped behind a stopped vehicle: the brake is held, the truck does not creep; when the vehicle
// drives away, the truck drives off.
TEST(MpcSafety, StandstillHoldAndDriveOff) {
  const auto params = vehicle::loadDefaultTruck();
  const vehicle::BicycleModel plant(params);
  MpcSettings s = centreGaps();
  MpcController mpc(params, s);
  State z = startAt(0.0);
  Input u_prev = Input::Zero();
  OtherVehicle lead;
  lead.x_m = s.min_distance_m + 0.2;  // stopped just beyond the safe distance
  int holds = 0;
  for (int k = 0; k < 200; ++k) {
    const Window w(s.horizon, z[kX], 10.0);
    const auto& r = mpc.step(w.input(z, u_prev, std::span(&lead, 1)));
    ASSERT_EQ(r.status, MpcStatus::kOptimal) << k;
    holds += r.standstill_hold;
    z = plantStep(plant, z, r.u);
    u_prev = r.u;
  }
  EXPECT_GT(holds, 150);
  EXPECT_LT(std::abs(z[kX]), 0.01);  // no creep in 10 s
  EXPECT_GE(lead.x_m - z[kX], s.min_distance_m);
  // The way clears: the vehicle drives off at 10 m/s.
  lead.speed_mps = 10.0;
  for (int k = 0; k < 200; ++k) {
    const Window w(s.horizon, z[kX], 10.0);
    const auto& r = mpc.step(w.input(z, u_prev, std::span(&lead, 1)));
    ASSERT_EQ(r.status, MpcStatus::kOptimal) << k;
    z = plantStep(plant, z, r.u);
    u_prev = r.u;
    lead.x_m += 10.0 * kDt;
  }
  EXPECT_GT(z[kVx], 5.0);
}

// The fallback never accelerates (even from an accelerating command), brakes at least at the
// comfort deceleration, at most at the emergency one, and never plans a negative speed.
// The hold fades in as the truck comes to rest: rolling at half standstill_speed_mps towards a
// stopped vehicle the command is the plan's, or half standstill_hold_decel_mps2 where that brakes
// harder; at rest the whole hold. (Stepping to the full hold while still rolling stopped the
// four-wheel truck with a jolt, 2.4 m/s^2 at a plant step after a 0.5 m/s^2 stop.)
TEST(MpcSafety, StandstillHoldFadesInAsTheTruckComesToRest) {
  const auto params = vehicle::loadDefaultTruck();
  MpcSettings s = centreGaps();
  OtherVehicle lead;
  lead.x_m = s.min_distance_m + 1.0;
  for (const double v0 : {0.0, 0.5 * s.standstill_speed_mps}) {
    MpcController mpc(params, s);
    const State z = startAt(v0);
    const Window w(s.horizon, z[kX], 10.0);
    const auto& r = mpc.step(w.input(z, Input::Zero(), std::span(&lead, 1)));
    ASSERT_EQ(r.status, MpcStatus::kOptimal);
    ASSERT_TRUE(r.standstill_hold) << v0;
    const double hold = (1.0 - v0 / s.standstill_speed_mps) * s.standstill_hold_decel_mps2;
    EXPECT_NEAR(r.u[kAccel], std::min(r.u_pred[0][kAccel], -hold), 1e-9) << v0;
    if (v0 > 0.0) {
      EXPECT_GT(r.u[kAccel], -s.standstill_hold_decel_mps2 + 0.1);
    }
  }
}

TEST(MpcSafety, FallbackNeverAcceleratesNorReverses) {
  const auto params = vehicle::loadDefaultTruck();
  const vehicle::BicycleModel model(params);
  MpcSettings s = centreGaps();
  s.emergency_braking = false;  // the thesis' hard rows: infeasible below, so the fallback runs
  MpcController mpc(params, s);
  OtherVehicle stopped;
  stopped.x_m = 3.0;
  const Window w(s.horizon, 0.0, 10.0);
  const auto& r = mpc.step(w.input(startAt(0.6), Input(1.0, 0.0), std::span(&stopped, 1)));
  ASSERT_EQ(r.status, MpcStatus::kFallback);
  for (const auto& u : r.u_pred) {
    EXPECT_LE(u[kAccel], 0.0);
    EXPECT_GE(u[kAccel], s.accel_min_mps2 - 1e-12);
  }
  for (const auto& z : r.z_pred) EXPECT_GE(z[kVx], -1e-9);
}

}  // namespace
}  // namespace truckmpc::mpc
