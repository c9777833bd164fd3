// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

#include "truckmpc/vehicle/powertrain.hpp"
#include "truckmpc/vehicle/vehicle_file.hpp"

#include "support/vehicle_yaml.hpp"

namespace truckmpc::vehicle {
namespace {

using truckmpc::testing::loadTruckWith;

class PowertrainTest : public ::testing::Test {
 protected:
  PowertrainParams p = loadDefaultTruck().powertrain;
  Powertrain pt{p};
  // Wheel speed that puts the engine at `rpm` in `gear` [rad/s].
  double wheelSpeedAt(int gear, double rpm) const {
    return rpm * kRadPerSecPerRpm / (p.gear_ratios[gear - 1] * p.final_drive_ratio);
  }
};

TEST_F(PowertrainTest, FullLoadMapInterpolatesLinearlyAndHoldsItsEnds) {
  const auto& rpm = p.torque_map_rpm;
  const auto& nm = p.torque_map_nm;
  for (std::size_t i = 0; i < rpm.size(); ++i) {
    EXPECT_NEAR(pt.fullLoadTorqueNm(rpm[i] * kRadPerSecPerRpm), nm[i], 1e-9);
  }
  for (std::size_t i = 1; i < rpm.size(); ++i) {
    const double mid = 0.5 * (rpm[i - 1] + rpm[i]) * kRadPerSecPerRpm;
    EXPECT_NEAR(pt.fullLoadTorqueNm(mid), 0.5 * (nm[i - 1] + nm[i]), 1e-9);
    EXPECT_NEAR(pt.fullLoadTorqueSlope(mid),
                (nm[i] - nm[i - 1]) / ((rpm[i] - rpm[i - 1]) * kRadPerSecPerRpm), 1e-9);
  }
  EXPECT_DOUBLE_EQ(pt.fullLoadTorqueNm(0.0), nm.front());
  EXPECT_DOUBLE_EQ(pt.fullLoadTorqueNm(1e4), nm.back());
}

TEST_F(PowertrainTest, EngineTorqueIsMapTimesThrottleMinusFrictionEq214And215) {
  const int gear = 6;
  const double w = wheelSpeedAt(gear, 1200.0);
  const double we = 1200.0 * kRadPerSecPerRpm;
  for (double tp : {0.0, 0.3, 1.0}) {
    const PowertrainOutput out = pt.evaluate(gear, w, tp);
    EXPECT_FALSE(out.clutch_slipping);
    EXPECT_NEAR(out.engine_speed_rad_s, we, 1e-9);  // stiff clutch: omega_e = omega_w gG gf
    const double te = pt.fullLoadTorqueNm(we) * tp - (50.0 + 0.021 * we);  // eq. 2.14, 2.15
    EXPECT_NEAR(out.engine_torque_nm, te, 1e-9);
    EXPECT_NEAR(out.axle_torque_nm,
                te * p.gear_ratios[gear - 1] * p.final_drive_ratio * p.gear_efficiency *
                    p.final_drive_efficiency,
                1e-6);
  }
}

TEST_F(PowertrainTest, AxleTorqueSlopeMatchesFiniteDifference) {
  for (int gear : {1, 4, 9, 12}) {
    for (double rpm : {700.0, 1150.0, 1600.0}) {
      const double w = wheelSpeedAt(gear, rpm), h = 1e-6;
      const double fd = (pt.evaluate(gear, w + h, 0.7).axle_torque_nm -
                         pt.evaluate(gear, w - h, 0.7).axle_torque_nm) /
                        (2.0 * h);
      EXPECT_NEAR(pt.evaluate(gear, w, 0.7).daxle_torque_dwheel_speed, fd,
                  1e-5 * (1.0 + std::abs(fd)));
    }
  }
}

TEST_F(PowertrainTest, ClutchSlipsBelowIdleSoTheTruckCanPullAway) {
  const PowertrainOutput idle = pt.evaluate(1, 0.0, 0.0);
  EXPECT_TRUE(idle.clutch_slipping);
  EXPECT_DOUBLE_EQ(idle.engine_rpm, p.idle_rpm);
  EXPECT_EQ(idle.axle_torque_nm, 0.0);  // no throttle: no creep, and no backward drag
  const PowertrainOutput full = pt.evaluate(1, 0.0, 1.0);
  const double we = p.idle_rpm * kRadPerSecPerRpm;
  EXPECT_NEAR(full.engine_torque_nm, pt.fullLoadTorqueNm(we) - pt.frictionTorqueNm(we), 1e-9);
  EXPECT_GT(full.axle_torque_nm, 0.0);
}

TEST_F(PowertrainTest, ShiftsUpAboveUpshiftAndDownBelowDownshiftOneGearAtATime) {
  for (int gear = 1; gear <= pt.numGears(); ++gear) {
    const double up = wheelSpeedAt(gear, p.upshift_rpm + 1.0);
    const double down = wheelSpeedAt(gear, p.downshift_rpm - 1.0);
    const double mid = wheelSpeedAt(gear, 0.5 * (p.upshift_rpm + p.downshift_rpm));
    EXPECT_EQ(pt.selectGear(gear, mid), gear);
    EXPECT_EQ(pt.selectGear(gear, up), gear < pt.numGears() ? gear + 1 : gear);
    EXPECT_EQ(pt.selectGear(gear, down), gear > 1 ? gear - 1 : gear);
  }
}

TEST_F(PowertrainTest, NeverHuntsAtAnyFixedWheelSpeed) {
  // At a fixed wheel speed, repeated decisions settle in a gear and never return to a gear they
  // left (monotone gear sequence).
  for (double w = 0.0; w < 120.0; w += 0.05) {
    for (int start = 1; start <= pt.numGears(); ++start) {
      int g = start, dir = 0;
      for (int k = 0; k < 2 * pt.numGears(); ++k) {
        const int next = pt.selectGear(g, w);
        const int d = next - g;
        if (d != 0) {
          ASSERT_TRUE(dir == 0 || d == dir) << "hunting at w=" << w << " from gear " << start;
          dir = d;
        }
        g = next;
      }
      EXPECT_EQ(pt.selectGear(g, w), g);
    }
  }
}

TEST_F(PowertrainTest, MatchingGearIsTheLowestGearNotAboveUpshift) {
  for (double v : {1.0, 5.0, 10.0, 20.0, 25.0}) {
    const double w = v / 0.5;
    const int g = pt.matchingGear(w);
    EXPECT_LE(pt.engineSpeed(g, w), p.upshift_rpm * kRadPerSecPerRpm);
    if (g > 1) {
      EXPECT_GT(pt.engineSpeed(g - 1, w), p.upshift_rpm * kRadPerSecPerRpm);
    }
  }
  EXPECT_EQ(pt.matchingGear(0.0), 1);
}

TEST_F(PowertrainTest, BrakeTorqueIsMaxTimesPedalEq219) {
  EXPECT_DOUBLE_EQ(pt.brakeTorqueNm(1.0), 84000.0);
  EXPECT_DOUBLE_EQ(pt.brakeTorqueNm(0.25), 21000.0);
}

TEST_F(PowertrainTest, ThrottleForInvertsTheSteadyAxleTorque) {
  const int gear = 8;
  const double w = wheelSpeedAt(gear, 1200.0);
  const double tp = pt.throttleFor(gear, w, 1500.0);
  EXPECT_NEAR(pt.evaluate(gear, w, tp).axle_torque_nm, 1500.0, 1e-6);
  EXPECT_EQ(pt.throttleFor(gear, w, -10.0), 0.0);
}

// ---- Governor -------------------------------------------------------------------------------

// The thesis truck with a governor from 1,900 to 2,200 rpm (inside the map, which ends at 2,100).
class GovernorTest : public PowertrainTest {
 protected:
  static constexpr double kStartRpm = 1900.0, kEndRpm = 2200.0;
  PowertrainParams governed() const {
    PowertrainParams q = p;
    q.governor_start_rpm = kStartRpm;
    q.governor_end_rpm = kEndRpm;
    return q;
  }
  Powertrain gov{governed()};
  // Wheel speed of the top speed in `gear` at full throttle against a constant resistance force
  // [N], by bisection of the axle-torque balance; the speed at which the net torque changes sign.
  static double topWheelSpeed(const Powertrain& pt, int gear, double force_n, double radius_m) {
    double lo = 0.0, hi = 1e4;  // [rad/s]: net torque > 0 at lo (first gear launch), < 0 at hi
    for (int k = 0; k < 200; ++k) {
      const double mid = 0.5 * (lo + hi);
      const double net = pt.evaluate(gear, mid, 1.0).axle_torque_nm - force_n * radius_m;
      (net > 0.0 ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
  }
};

TEST_F(GovernorTest, FullLoadTorqueIsZeroAtAndBeyondTheEndAndContinuousAtTheStart) {
  const double ws = kStartRpm * kRadPerSecPerRpm, we = kEndRpm * kRadPerSecPerRpm;
  EXPECT_EQ(gov.fullLoadTorqueNm(we), 0.0);
  EXPECT_EQ(gov.fullLoadTorqueNm(we + 1e-9), 0.0);
  EXPECT_EQ(gov.fullLoadTorqueNm(3000.0 * kRadPerSecPerRpm), 0.0);
  EXPECT_EQ(gov.fullLoadTorqueNm(1e6), 0.0);
  EXPECT_EQ(gov.fullLoadTorqueSlope(we + 1.0), 0.0);
  // Continuous at the start, equal to the map there (1,800 N m at 1,900 rpm).
  const double t_start = pt.fullLoadTorqueNm(ws);
  EXPECT_DOUBLE_EQ(t_start, 1800.0);
  EXPECT_DOUBLE_EQ(gov.fullLoadTorqueNm(ws), t_start);
  const double h = 1e-7;  // both one-sided slopes are below 10 N m s/rad: the jump is < 1e-6
  EXPECT_NEAR(gov.fullLoadTorqueNm(ws + h), t_start, 1e-5);
  EXPECT_NEAR(gov.fullLoadTorqueNm(ws - h), t_start, 1e-5);
  // The droop line: half the start torque halfway through the band, with its constant slope.
  EXPECT_NEAR(gov.fullLoadTorqueNm(0.5 * (ws + we)), 0.5 * t_start, 1e-9);
  const double mid = 0.3 * ws + 0.7 * we;
  const double fd = (gov.fullLoadTorqueNm(mid + 1e-4) - gov.fullLoadTorqueNm(mid - 1e-4)) / 2e-4;
  EXPECT_NEAR(gov.fullLoadTorqueSlope(mid), -t_start / (we - ws), 1e-9);
  EXPECT_NEAR(gov.fullLoadTorqueSlope(mid), fd, 1e-6);
  // Below the band the map is untouched.
  for (double rpm = 0.0; rpm <= kStartRpm; rpm += 7.0) {
    const double w = rpm * kRadPerSecPerRpm;
    EXPECT_EQ(gov.fullLoadTorqueNm(w), pt.fullLoadTorqueNm(w)) << rpm;
    EXPECT_EQ(gov.fullLoadTorqueSlope(w), pt.fullLoadTorqueSlope(w)) << rpm;
  }
}

TEST_F(GovernorTest, AxleTorqueSlopeMatchesFiniteDifferenceInTheBand) {
  for (int gear : {6, 12}) {
    for (double rpm : {1950.0, 2050.0, 2150.0}) {
      const double w = wheelSpeedAt(gear, rpm), h = 1e-6;
      const double fd = (gov.evaluate(gear, w + h, 0.8).axle_torque_nm -
                         gov.evaluate(gear, w - h, 0.8).axle_torque_nm) /
                        (2.0 * h);
      EXPECT_NEAR(gov.evaluate(gear, w, 0.8).daxle_torque_dwheel_speed, fd,
                  1e-5 * (1.0 + std::abs(fd)));
    }
  }
}

TEST_F(GovernorTest, DefaultIsTheMapHeldConstantBeyondItsEnd) {
  EXPECT_EQ(p.governor_start_rpm, 0.0);  // vehicles/thesis_truck.yaml sets no governor
  EXPECT_EQ(p.governor_end_rpm, 0.0);
  EXPECT_EQ(pt.fullLoadTorqueNm(3000.0 * kRadPerSecPerRpm), p.torque_map_nm.back());
}

TEST_F(GovernorTest, FrictionBrakesTheEngineBeyondTheEndAtFullThrottle) {
  for (double rpm : {kEndRpm, kEndRpm + 1.0, 2500.0, 4000.0}) {
    const PowertrainOutput out = gov.evaluate(12, wheelSpeedAt(12, rpm), 1.0);
    const double w = rpm * kRadPerSecPerRpm;
    EXPECT_NEAR(out.engine_torque_nm, -(50.0 + 0.021 * w), 1e-9);  // -T_f, eq. 2.15
    EXPECT_LT(out.axle_torque_nm, 0.0);
  }
}

TEST_F(GovernorTest, TopSpeedInTheHighestGearIsBoundedByTheGovernorEnd) {
  const int top = gov.numGears();
  const double R = 0.5;
  const double ws = kStartRpm * kRadPerSecPerRpm, we = kEndRpm * kRadPerSecPerRpm;
  // With no resistance the engine balances its friction on the droop line:
  //   T_s (w_e - w) / (w_e - w_s) = c0 + c1 w.
  const double ts = 1800.0, c0 = 50.0, c1 = 0.021;
  const double w_free = (ts * we / (we - ws) - c0) / (ts / (we - ws) + c1);
  const double g = p.gear_ratios.back() * p.final_drive_ratio;
  EXPECT_NEAR(topWheelSpeed(gov, top, 0.0, R) * g, w_free, 1e-6);
  EXPECT_LT(w_free, we);
  for (double force : {0.0, 200.0, 500.0, 1000.0, 2000.0}) {
    const double w_top = topWheelSpeed(gov, top, force, R) * g;  // engine speed [rad/s]
    EXPECT_LT(w_top, we) << force;
    EXPECT_LE(w_top, w_free + 1e-9) << force;  // resistance only lowers it
    // Without a governor the map's 1,300 N m beyond 2,100 rpm outpulls these resistances far
    // past 2,200 rpm: the bound is the governor's.
    EXPECT_GT(topWheelSpeed(pt, top, force, R) * g, 1.5 * we) << force;
  }
}

// ---- Speed limiter ------------------------------------------------------------------------

TEST_F(PowertrainTest, SpeedLimiterCapsTheThrottleLinearlyBelowTheLimit) {
  for (double v : {-5.0, 0.0, 10.0, 30.0, 100.0}) {
    for (double tp : {0.0, 0.4, 1.0}) EXPECT_EQ(pt.limitThrottle(tp, v), tp);  // off by default
  }
  PowertrainParams q = p;
  q.speed_limit_mps = 90.0 / 3.6;  // 92/6/EEC, N3
  q.speed_limit_band_mps = 1.0;
  const Powertrain lim(q);
  const double vl = q.speed_limit_mps;
  for (double tp : {0.0, 0.3, 0.8, 1.0}) {
    EXPECT_EQ(lim.limitThrottle(tp, 0.0), tp);
    EXPECT_EQ(lim.limitThrottle(tp, vl - 1.0), tp);   // ceiling 1
    EXPECT_EQ(lim.limitThrottle(tp, vl), 0.0);        // cut at the limit
    EXPECT_EQ(lim.limitThrottle(tp, vl + 5.0), 0.0);  // and beyond
    EXPECT_NEAR(lim.limitThrottle(tp, vl - 0.5), std::min(tp, 0.5), 1e-12);
    EXPECT_NEAR(lim.limitThrottle(tp, vl - 0.25), std::min(tp, 0.25), 1e-12);
  }
  EXPECT_EQ(lim.limitThrottle(1.0, std::nan("")), 0.0);
  EXPECT_EQ(lim.limitThrottle(std::nan(""), 10.0), 0.0);
}

TEST_F(PowertrainTest, SpeedLimiterHoldsTheTruckBelowTheLimitOnALevelRoad) {
  // Full throttle demand in top gear against air drag and rolling resistance (eq. 2.10, 2.12):
  // the net force is positive at limit - band and negative at the limit, so the steady speed
  // lies between them.
  PowertrainParams q = p;
  q.speed_limit_mps = 90.0 / 3.6;
  const Powertrain lim(q);
  const ChassisParams c = loadDefaultTruck().chassis;
  const double R = 0.5;
  auto net = [&](double v) {
    const double w = v / R;
    const int gear = lim.matchingGear(w);
    const double resist =
        0.5 * c.drag_coefficient * c.frontal_area_m2 * c.air_density_kg_m3 * v * v +
        c.rolling_resistance_coeff * c.mass_kg * 9.81;
    return lim.evaluate(gear, w, lim.limitThrottle(1.0, v)).axle_torque_nm / R - resist;
  };
  EXPECT_GT(net(q.speed_limit_mps - q.speed_limit_band_mps), 0.0);
  EXPECT_LT(net(q.speed_limit_mps), 0.0);
}

// ---- Engine inertia and the open clutch -----------------------------------------------------

TEST_F(PowertrainTest, ReflectedEngineInertiaIsJeGammaSquaredEta) {
  for (int gear = 1; gear <= pt.numGears(); ++gear) {
    EXPECT_EQ(pt.reflectedEngineInertiaKgm2(gear), 0.0);  // neglected by default (thesis)
  }
  PowertrainParams q = p;
  q.engine_inertia_kgm2 = 5.15;  // VECTO generic 12.7 l engine incl. clutch
  q.gear_efficiency = 0.98;
  q.final_drive_efficiency = 0.97;
  const Powertrain in(q);
  for (int gear = 1; gear <= in.numGears(); ++gear) {
    const double gamma = q.gear_ratios[gear - 1] * q.final_drive_ratio;
    const double expected = 5.15 * gamma * gamma * 0.98 * 0.97;
    EXPECT_NEAR(in.reflectedEngineInertiaKgm2(gear), expected, 1e-12 * expected);
    EXPECT_EQ(in.reflectedEngineInertiaKgm2(gear, false), 0.0);  // clutch open
    // evaluate() reports it with the clutch stiff and 0 while it slips at idle.
    const double w_stiff = wheelSpeedAt(gear, 1200.0);
    EXPECT_NEAR(in.evaluate(gear, w_stiff, 0.5).reflected_inertia_kgm2, expected, 1e-12 * expected);
    EXPECT_EQ(in.evaluate(gear, 0.0, 0.5).reflected_inertia_kgm2, 0.0);
  }
  // First gear of the thesis truck: 5.15 (11.38 * 2.59)^2 0.9506 = 4,253 kg m^2 at the axle,
  // 17,012 kg of equivalent mass at R = 0.5 m: as much as the truck itself.
  EXPECT_NEAR(in.reflectedEngineInertiaKgm2(1) / 0.25, 17012.0, 1.0);
}

TEST_F(PowertrainTest, OpenClutchPassesNoTorqueAndDecouplesTheEngine) {
  for (int gear : {1, 5, 12}) {
    for (double rpm : {300.0, 1200.0, 2500.0}) {
      const double w = wheelSpeedAt(gear, rpm);
      const PowertrainOutput open = pt.evaluate(gear, w, 1.0, false);
      EXPECT_EQ(open.axle_torque_nm, 0.0);
      EXPECT_EQ(open.engine_torque_nm, 0.0);
      EXPECT_EQ(open.daxle_torque_dwheel_speed, 0.0);
      EXPECT_EQ(open.reflected_inertia_kgm2, 0.0);
      EXPECT_NEAR(open.engine_rpm, std::max(rpm, p.idle_rpm), 1e-9);
      // Engaged, the four-argument form is the three-argument one.
      const PowertrainOutput a = pt.evaluate(gear, w, 0.6, true), b = pt.evaluate(gear, w, 0.6);
      EXPECT_EQ(a.axle_torque_nm, b.axle_torque_nm);
      EXPECT_EQ(a.engine_rpm, b.engine_rpm);
    }
  }
}

// ---- Vehicle file ---------------------------------------------------------------------------

TEST(PowertrainFile, NewKeysAreOptionalWithDefaultsThatAreTheThesisModel) {
  const PowertrainParams d;
  const PowertrainParams q = loadDefaultTruck().powertrain;  // sets none of them
  EXPECT_EQ(q.governor_start_rpm, 0.0);
  EXPECT_EQ(q.governor_end_rpm, 0.0);
  EXPECT_EQ(q.speed_limit_mps, 0.0);
  EXPECT_EQ(q.speed_limit_band_mps, d.speed_limit_band_mps);
  EXPECT_EQ(q.shift_interruption_s, 0.0);
  EXPECT_EQ(q.shift_dwell_s, 0.0);
  EXPECT_EQ(q.engine_inertia_kgm2, 0.0);
}

TEST(PowertrainFile, NewKeysAreLoaded) {
  VehicleParams v;
  ASSERT_EQ(loadTruckWith("powertrain",
                          "  governor_start_rpm: 2000\n  governor_end_rpm: 2200\n"
                          "  speed_limit_mps: 25\n  speed_limit_band_mps: 0.5\n"
                          "  shift_interruption_s: 0.8\n  shift_dwell_s: 2\n"
                          "  engine_inertia_kgm2: 5.15\n",
                          &v),
            "");
  EXPECT_EQ(v.powertrain.governor_start_rpm, 2000.0);
  EXPECT_EQ(v.powertrain.governor_end_rpm, 2200.0);
  EXPECT_EQ(v.powertrain.speed_limit_mps, 25.0);
  EXPECT_EQ(v.powertrain.speed_limit_band_mps, 0.5);
  EXPECT_EQ(v.powertrain.shift_interruption_s, 0.8);
  EXPECT_EQ(v.powertrain.shift_dwell_s, 2.0);
  EXPECT_EQ(v.powertrain.engine_inertia_kgm2, 5.15);
}

TEST(PowertrainFile, OutOfRangeValuesNameTheFieldAndTheRange) {
  const struct {
    const char* yaml;
    const char* field;
    const char* allowed;
  } cases[] = {
      {"  governor_end_rpm: 6000\n", "powertrain.governor_end_rpm", "[0, 5000]"},
      {"  governor_start_rpm: -1\n", "powertrain.governor_start_rpm", "[0, 5000]"},
      {"  governor_start_rpm: 2200\n  governor_end_rpm: 2000\n", "powertrain.governor_end_rpm",
       "governor_start_rpm < governor_end_rpm"},
      {"  governor_start_rpm: 500\n  governor_end_rpm: 2000\n", "powertrain.governor_start_rpm",
       "idle_rpm"},
      {"  governor_end_rpm: 2200\n", "powertrain.governor_start_rpm", "both 0"},
      {"  speed_limit_mps: -3\n", "powertrain.speed_limit_mps", "[0, 100]"},
      {"  speed_limit_band_mps: 0\n", "powertrain.speed_limit_band_mps", "(0, 10]"},
      {"  shift_interruption_s: 6\n", "powertrain.shift_interruption_s", "[0, 5]"},
      {"  shift_dwell_s: -0.1\n", "powertrain.shift_dwell_s", "[0, 30]"},
      {"  engine_inertia_kgm2: 80\n", "powertrain.engine_inertia_kgm2", "[0, 50]"},
  };
  for (const auto& c : cases) {
    const std::string err = loadTruckWith("powertrain", c.yaml);
    EXPECT_NE(err.find(c.field), std::string::npos) << c.yaml << " -> " << err;
    EXPECT_NE(err.find(c.allowed), std::string::npos) << c.yaml << " -> " << err;
  }
}

}  // namespace
}  // namespace truckmpc::vehicle
