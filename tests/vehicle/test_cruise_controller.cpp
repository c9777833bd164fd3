// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "truckmpc/vehicle/cruise_controller.hpp"
#include "truckmpc/vehicle/four_wheel_plant.hpp"
#include "truckmpc/vehicle/vehicle_file.hpp"

namespace truckmpc::vehicle {
namespace {

constexpr double kDt = 1e-3;  // plant step, thesis table 5.1 [s]

TEST(CruiseController, PedalsAreInRangeAndNeverBothNonZero) {
  CruiseController cc(loadDefaultTruck().cruise);
  for (double e = -40.0; e <= 40.0; e += 0.01) {
    const Pedals p = cc.update(10.0 + e, 10.0, kDt);
    EXPECT_GE(p.throttle, 0.0);
    EXPECT_LE(p.throttle, 1.0);
    EXPECT_GE(p.brake, 0.0);
    EXPECT_LE(p.brake, 1.0);
    EXPECT_TRUE(p.throttle == 0.0 || p.brake == 0.0);
  }
}

TEST(CruiseController, ProportionalPlusIntegralBelowSaturation) {
  CruiseControlParams p{0.05, 0.0003, 0.5};
  CruiseController cc(p);
  cc.reset(0.02);
  const Pedals a = cc.update(11.0, 10.0, 0.1);
  EXPECT_NEAR(cc.integral(), 0.02 + 0.0003 * 1.0 * 0.1, 1e-15);
  EXPECT_NEAR(a.throttle, 0.05 * 1.0 + cc.integral(), 1e-15);
  const Pedals b = cc.update(5.0, 10.0, 0.1);  // e = -5: u = -0.25 + I < 0 -> brake
  EXPECT_EQ(b.throttle, 0.0);
  EXPECT_NEAR(b.brake, 0.25 - cc.integral(), 1e-15);
}

TEST(CruiseController, AntiWindupFreezesTheIntegralInSaturationAndBoundsIt) {
  CruiseControlParams p{0.05, 0.01, 0.3};
  CruiseController cc(p);
  for (int k = 0; k < 100000; ++k) cc.update(1e9, 0.0, kDt);  // saturated at full throttle
  EXPECT_EQ(cc.integral(), 0.0);
  // Unsaturated but with a persistent error: the integral stops at its bound.
  for (int k = 0; k < 1000000; ++k) cc.update(10.5, 10.0, kDt);
  EXPECT_DOUBLE_EQ(cc.integral(), 0.3);
  // The command recovers immediately when the error changes sign (no wound-up integral).
  const Pedals q = cc.update(0.0, 10.0, kDt);
  EXPECT_EQ(q.throttle, 0.0);
  EXPECT_GT(q.brake, 0.0);
}

TEST(CruiseController, NonFiniteReferenceNeverPoisonsTheIntegral) {
  CruiseController cc(loadDefaultTruck().cruise);
  cc.update(std::nan(""), 5.0, kDt);
  cc.update(INFINITY, 5.0, kDt);
  cc.update(-INFINITY, 5.0, kDt);
  EXPECT_TRUE(std::isfinite(cc.integral()));
}

// The four-wheel plant under the cruise controller, on a straight road.
class CruiseOnPlant : public ::testing::Test {
 protected:
  VehicleParams params = loadDefaultTruck();
  FourWheelPlant plant{params};
  void startAt(double v_mps) {
    State z = State::Zero();
    z[kVx] = v_mps;
    plant.reset(z);
  }
};

TEST_F(CruiseOnPlant, HoldsAConstantReferenceWithin5cmPerSecond) {
  startAt(10.0);
  for (int k = 0; k < 20000; ++k) plant.step(10.0, 0.0);  // settle 20 s
  double worst = 0.0;
  for (int k = 0; k < 60000; ++k) {
    plant.step(10.0, 0.0);
    worst = std::max(worst, std::abs(plant.state()[kVx] - 10.0));
  }
  EXPECT_LT(worst, 0.05);
  EXPECT_EQ(plant.gear(), 8);  // 10 m/s: 1,217 rpm in 8th, 1,499 rpm in 7th
}

TEST_F(CruiseOnPlant, StepFrom5To10TakesAbout20sWithoutOvershootFigure24) {
  startAt(5.0);
  for (int k = 0; k < 5000; ++k) plant.step(5.0, 0.0);  // steady at 5 m/s
  ASSERT_NEAR(plant.state()[kVx], 5.0, 0.01);
  const double v0 = plant.state()[kVx], v1 = 10.0;
  double t90 = -1.0, vmax = v0;
  struct Shift {
    int from, to;
    double rpm_before;
  };
  std::vector<Shift> shifts;
  int gear = plant.gear();
  const Powertrain& pt = plant.powertrain();
  double settled_error = 0.0;          // over the last 20 s
  for (int k = 1; k <= 200000; ++k) {  // 200 s: long enough for a late, slow overshoot
    plant.step(v1, 0.0);
    const double v = plant.state()[kVx];
    vmax = std::max(vmax, v);
    if (k > 180000) settled_error = std::max(settled_error, std::abs(v - v1));
    if (t90 < 0.0 && v >= v0 + 0.9 * (v1 - v0)) t90 = k * kDt;
    if (plant.gear() != gear) {
      const auto& d = plant.diagnostics();
      const double w_drive =
          0.5 * (d.wheels[kRearLeft].speed_rad_s + d.wheels[kRearRight].speed_rad_s);
      shifts.push_back({gear, plant.gear(), pt.engineSpeed(gear, w_drive) / kRadPerSecPerRpm});
      gear = plant.gear();
    }
  }
  EXPECT_GE(t90, 15.0);
  EXPECT_LE(t90, 25.0);
  EXPECT_LT((vmax - v1) / (v1 - v0), 0.01);
  EXPECT_LT(settled_error, 0.05);  // and, settled, holds the new reference
  // Up-shifts in order 5 -> 6 -> 7 -> 8, each just above 1,400 rpm (the engine gains about
  // 0.1 rpm per 1 ms step at these accelerations).
  ASSERT_EQ(shifts.size(), 3u);
  for (std::size_t i = 0; i < shifts.size(); ++i) {
    EXPECT_EQ(shifts[i].from, 5 + static_cast<int>(i));
    EXPECT_EQ(shifts[i].to, shifts[i].from + 1);
    EXPECT_GT(shifts[i].rpm_before, params.powertrain.upshift_rpm);
    EXPECT_LT(shifts[i].rpm_before, params.powertrain.upshift_rpm + 2.0);
  }
}

TEST_F(CruiseOnPlant, StepFrom5To20EndsInAHighGearFigure26) {
  startAt(5.0);
  int gear = plant.gear();
  for (int k = 0; k < 120000; ++k) {
    plant.step(20.0, 0.0);
    ASSERT_GE(plant.gear(), gear) << "down-shift during acceleration at t=" << plant.time();
    ASSERT_LE(plant.gear(), gear + 1);
    gear = plant.gear();
  }
  EXPECT_GE(plant.gear(), 10);
  EXPECT_GT(plant.state()[kVx], 19.0);
  EXPECT_LT(plant.state()[kVx], 20.0 * 1.01);
}

}  // namespace
}  // namespace truckmpc::vehicle
