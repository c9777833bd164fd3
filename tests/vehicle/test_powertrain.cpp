// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#include <gtest/gtest.h>

#include <cmath>

#include "truckmpc/vehicle/powertrain.hpp"
#include "truckmpc/vehicle/vehicle_file.hpp"

namespace truckmpc::vehicle {
namespace {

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

}  // namespace
}  // namespace truckmpc::vehicle
