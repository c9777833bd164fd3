// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// The gap-keeping reference (MpcSettings::gap_reference, docs/controller.md "Following"): the
// slowed reference against the constant-time-gap law written out here independently, its
// invariants (never faster or farther than the given reference, on the given path, step 0
// untouched), no effect without a preceding vehicle, and the closed loop's steady gap against
// the closed form d_des(v_P) with the safe-distance rows inactive.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "mpc/detail/mpc_stages.hpp"
#include "truckmpc/mpc/mpc_controller.hpp"
#include "truckmpc/vehicle/bicycle_model.hpp"
#include "truckmpc/vehicle/vehicle_file.hpp"

namespace truckmpc::mpc {
namespace {

constexpr double kDt = 0.05;

MpcSettings centreGaps() {
  MpcSettings s;
  s.gap_between_bumpers = false;  // gaps from our CoG to its centre: closed forms stay simple
  return s;
}

// d_des(v) of the settings, written out: max(d_min, r + h v) + margin + extra + extra_h v.
double desiredGap(const MpcSettings& s, double v) {
  return std::max(s.min_distance_m, s.standstill_distance_m + s.headway_s * v) +
         s.distance_margin_m + s.follow_extra_gap_m + s.follow_extra_headway_s * v;
}

struct Straight {
  std::vector<State> z;
  std::vector<Input> u;
  Straight(int H, double x0, double v) : z(H + 1), u(H + 1, Input::Zero()) {
    for (int i = 0; i <= H; ++i) z[i] << x0 + v * kDt * i, 0, 0, v, 0, 0;
  }
};

MpcInput inputOf(const Straight& w, const State& z0, std::span<const OtherVehicle> v) {
  MpcInput in;
  in.z0 = z0;
  in.z_ref = w.z;
  in.u_ref = w.u;
  in.vehicles = v;
  return in;
}

OtherVehicle leadAt(double x, double v) {
  OtherVehicle o;
  o.x_m = x;
  o.speed_mps = v;
  return o;
}

TEST(GapReference, NoVehicleOrNoneAheadLeavesTheReference) {
  const MpcSettings s = centreGaps();
  detail::GapReference g;
  g.resize(s.horizon);
  const Straight w(s.horizon, 0.0, 10.0);
  State z0 = w.z[0];
  EXPECT_FALSE(detail::gapReference(s, inputOf(w, z0, {}), {}, g));
  const OtherVehicle behind = leadAt(-30.0, 12.0);
  EXPECT_FALSE(detail::gapReference(s, inputOf(w, z0, std::span(&behind, 1)), {}, g));
  // Far ahead: the law asks for more than the reference, which is kept.
  const OtherVehicle far = leadAt(500.0, 10.0);
  EXPECT_FALSE(detail::gapReference(s, inputOf(w, z0, std::span(&far, 1)), {}, g));
  // In the next lane (3.5 m to the side): not in our lane.
  OtherVehicle side = leadAt(20.0, 5.0);
  side.y_m = 3.5;
  EXPECT_FALSE(detail::gapReference(s, inputOf(w, z0, std::span(&side, 1)), {}, g));
}

// A lead at exactly d_des(v_P) moving at v_P, our reference asking for 10 m/s from v_P: the
// slowed reference holds v_P at every step, positions v_P k T_s.
TEST(GapReference, SteadyFollowingHoldsTheLeadSpeed) {
  const MpcSettings s = centreGaps();
  const double vp = 8.0;
  Straight w(s.horizon, 0.0, 10.0);
  w.z[0][kVx] = vp;
  const OtherVehicle lead = leadAt(desiredGap(s, vp), vp);
  detail::GapReference g;
  g.resize(s.horizon);
  ASSERT_TRUE(detail::gapReference(s, inputOf(w, w.z[0], std::span(&lead, 1)), {}, g));
  for (int k = 0; k <= s.horizon; ++k) {
    EXPECT_NEAR(g.z[k][kVx], vp, 1e-9) << k;
    EXPECT_NEAR(g.z[k][kX], vp * kDt * k, 1e-9) << k;
    EXPECT_NEAR(g.z[k][kY], 0.0, 1e-12);
    EXPECT_NEAR(g.u[k][kAccel], 0.0, 1e-9) << k;
  }
}

// The law integrated here step by step (trapezoidal positions), for a gap above and one below
// d_des: v_{k+1} = clamp(min(v_ref, v_P + (gap_k - d_des(v_k)) / T), v_k + a_min T_s, v_k + a_max
// T_s), and the reference resampled at those arc lengths on a straight line is x = s.
TEST(GapReference, FollowsTheConstantTimeGapLaw) {
  const MpcSettings s = centreGaps();
  for (const double offset : {-6.0, -1.0, 2.0, 9.0}) {
    const double vp = 7.0, v0 = 9.0;
    Straight w(s.horizon, 0.0, 10.0);
    w.z[0][kVx] = v0;
    const double x_lead = desiredGap(s, v0) + offset;
    const OtherVehicle lead = leadAt(x_lead, vp);
    detail::GapReference g;
    g.resize(s.horizon);
    ASSERT_TRUE(detail::gapReference(s, inputOf(w, w.z[0], std::span(&lead, 1)), {}, g));
    double x = 0.0, v = v0;
    for (int k = 0; k < s.horizon; ++k) {
      const double gap = x_lead + vp * kDt * k - x;
      double vn = std::min(10.0, vp + (gap - desiredGap(s, v)) / s.follow_time_constant_s);
      vn = std::clamp(vn, v + s.accel_min_mps2 * kDt, v + s.accel_max_mps2 * kDt);
      vn = std::clamp(vn, 0.0, 10.0);
      x = std::min(x + 0.5 * (v + vn) * kDt, 10.0 * kDt * (k + 1));
      v = vn;
      EXPECT_NEAR(g.z[k + 1][kVx], v, 1e-9) << offset << " " << k;
      EXPECT_NEAR(g.z[k + 1][kX], x, 1e-9) << offset << " " << k;
    }
  }
}

// On a circular arc with random leads: never faster than the given reference, never ahead of
// it along the path, on the arc (radius kept to the chord's sagitta), step 0 as given.
TEST(GapReference, StaysOnThePathAndBehindTheGivenReference) {
  const MpcSettings s = centreGaps();
  const double R = 60.0, v = 12.0;
  std::vector<State> z(s.horizon + 1);
  std::vector<Input> u(s.horizon + 1, Input::Zero());
  for (int i = 0; i <= s.horizon; ++i) {
    const double th = v * kDt * i / R;
    z[i] << R * std::sin(th), R * (1 - std::cos(th)), th, v, 0.0, v / R;
  }
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ahead(8.0, 30.0), speed(0.0, 12.0);
  const double sagitta = R * (1 - std::cos(0.5 * v * kDt / R));
  int changed = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const double th = ahead(rng) / R, vp = speed(rng);
    OtherVehicle lead;
    lead.x_m = R * std::sin(th);
    lead.y_m = R * (1 - std::cos(th));
    lead.heading_rad = th;
    lead.speed_mps = vp;
    MpcInput in;
    in.z0 = z[0];
    in.z_ref = z;
    in.u_ref = u;
    in.vehicles = std::span(&lead, 1);
    detail::GapReference g;
    g.resize(s.horizon);
    if (!detail::gapReference(s, in, {}, g)) continue;
    ++changed;
    EXPECT_EQ(g.z[0][kX], z[0][kX]);
    EXPECT_EQ(g.z[0][kY], z[0][kY]);
    double prev_arc = 0.0;
    for (int k = 0; k <= s.horizon; ++k) {
      const double r = std::hypot(g.z[k][kX], g.z[k][kY] - R);
      EXPECT_NEAR(r, R, sagitta + 1e-9) << trial << " " << k;
      const double arc = R * std::atan2(g.z[k][kX], R - g.z[k][kY]);
      EXPECT_LE(arc, v * kDt * k + 1e-9);
      EXPECT_GE(arc, prev_arc - 1e-9);  // never backwards
      prev_arc = arc;
      EXPECT_LE(g.z[k][kVx], v + 1e-12);
      EXPECT_GE(g.z[k][kVx], 0.0);
      EXPECT_NEAR(g.z[k][kYawRate], g.z[k][kVx] / R, 1e-9);  // v kappa at the slowed speed
    }
  }
  EXPECT_GT(changed, 100);
}

// Closed loop on the bicycle plant behind a lead at constant speed: the gap settles at d_des(v_P)
// (the law's fixed point) with the safe-distance rows not binding; without the gap-keeping
// reference the truck rides on d_safe + margin with the rows binding.
double steadyGap(bool gap_reference, bool& binding_at_end) {
  const auto params = vehicle::loadDefaultTruck();
  MpcSettings s = centreGaps();
  s.gap_reference = gap_reference;
  MpcController ctrl(params, s);
  const vehicle::BicycleModel plant(params);
  const double vp = 8.0;
  State z = State::Zero();
  z[kVx] = vp;
  double x_lead = 40.0;
  for (int k = 0; k < 1200; ++k) {
    // Re-anchored at us and from our speed up at a_max, as the simulator does.
    Straight ww(s.horizon, z[kX], 10.0);
    double x = z[kX], v_prev = 0.0;
    for (int i = 0; i <= s.horizon; ++i) {
      const double v = std::min(10.0, z[kVx] + s.accel_max_mps2 * kDt * i);
      if (i > 0) x += 0.5 * (v_prev + v) * kDt;
      ww.z[i][kX] = x;
      ww.z[i][kVx] = v;
      v_prev = v;
    }
    const OtherVehicle lead = leadAt(x_lead, vp);
    const auto& r = ctrl.step(inputOf(ww, z, std::span(&lead, 1)));
    EXPECT_EQ(r.status, MpcStatus::kOptimal);
    binding_at_end = r.distance_constraint_binding;
    z = plant.step(z, r.u, kDt);
    x_lead += vp * kDt;
  }
  EXPECT_NEAR(z[kVx], vp, 0.02);
  return x_lead - z[kX];
}

TEST(GapReference, ClosedLoopSettlesAtTheDesiredGap) {
  const MpcSettings s = centreGaps();
  bool binding = true;
  const double with = steadyGap(true, binding);
  EXPECT_NEAR(with, desiredGap(s, 8.0), 0.2);
  EXPECT_FALSE(binding);
  const double without = steadyGap(false, binding);
  EXPECT_TRUE(binding);
  const double d_safe = std::max(s.min_distance_m, s.standstill_distance_m + s.headway_s * 8.0);
  EXPECT_NEAR(without, d_safe + s.distance_margin_m, 0.2);
}

}  // namespace
}  // namespace truckmpc::mpc
