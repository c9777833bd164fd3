// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "truckmpc/vehicle/cruise_controller.hpp"
#include "truckmpc/vehicle/four_wheel_plant.hpp"
#include "truckmpc/vehicle/vehicle_file.hpp"

#include "support/vehicle_yaml.hpp"

namespace truckmpc::vehicle {
namespace {

constexpr double kDt = 1e-3;  // plant step, thesis table 5.1 [s]

using truckmpc::testing::loadTruckWith;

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
  CruiseControlParams p{.kp_per_mps = 0.05, .ki_per_m = 0.0003, .max_integral = 0.5};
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
  CruiseControlParams p{.kp_per_mps = 0.05, .ki_per_m = 0.01, .max_integral = 0.3};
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

// The thesis PI controller as it was before stop-and-hold, the set-point ramp and the
// feedforward (a verbatim copy): the oracle for "the defaults reproduce today's controller".
class ThesisPi {
 public:
  explicit ThesisPi(const CruiseControlParams& p) : p_(p) {}
  void reset(double integral) {
    integral_ = clampAbs(integral, p_.max_integral);
    command_ = integral_;
  }
  Pedals update(double v_ref_mps, double v_mps, double dt_s) {
    double e = v_ref_mps - v_mps;
    if (e != e) e = 0.0;
    double u = p_.kp_per_mps * e + integral_;
    const bool saturated_up = u >= 1.0 && e > 0.0;
    const bool saturated_down = u <= -1.0 && e < 0.0;
    if (!saturated_up && !saturated_down) {
      integral_ = clampAbs(integral_ + p_.ki_per_m * e * dt_s, p_.max_integral);
      u = p_.kp_per_mps * e + integral_;
    }
    command_ = u;
    Pedals p;
    if (u > 0.0) {
      p.throttle = u < 1.0 ? u : 1.0;
    } else if (u < 0.0) {
      p.brake = -u < 1.0 ? -u : 1.0;
    }
    return p;
  }
  double integral() const { return integral_; }
  double command() const { return command_; }

 private:
  static double clampAbs(double x, double b) { return x > b ? b : (x < -b ? -b : x); }
  CruiseControlParams p_;
  double integral_ = 0.0, command_ = 0.0;
};

TEST(CruiseController, DefaultsReproduceTheThesisPiBitForBitOutsideStopAndHold) {
  const CruiseControlParams params = loadDefaultTruck().cruise;
  EXPECT_EQ(params.max_accel_mps2, 0.0);  // the ramp is off for the thesis truck
  EXPECT_EQ(params.max_decel_mps2, 0.0);
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> ref(-2.0, 30.0), speed(0.0, 30.0), jump(0.0, 1.0);
  for (int run = 0; run < 20; ++run) {
    CruiseController cc(params);
    ThesisPi old(params);
    const double i0 = 0.6 * jump(rng) - 0.3;
    cc.reset(i0);
    old.reset(i0);
    double v_ref = ref(rng), v = speed(rng);
    for (int k = 0; k < 20000; ++k) {
      if (jump(rng) < 0.001) v_ref = ref(rng);  // steps of the reference
      if (jump(rng) < 0.0005) v_ref = std::nan("");
      v = std::max(0.0, v + 0.02 * (jump(rng) - 0.5));
      // Stop commands (hold, and no throttling integral) are the one intended change; keep the
      // sequence outside them.
      if (v_ref <= params.stop_reference_mps) v_ref = params.stop_reference_mps + 1.0;
      const double dt = k % 3 == 0 ? 1e-3 : 0.02;
      const Pedals a = cc.update(v_ref, v, dt), b = old.update(v_ref, v, dt);
      ASSERT_EQ(a.throttle, b.throttle) << run << " " << k;
      ASSERT_EQ(a.brake, b.brake) << run << " " << k;
      ASSERT_EQ(cc.integral(), old.integral()) << run << " " << k;
      ASSERT_EQ(cc.command(), old.command()) << run << " " << k;
      ASSERT_FALSE(cc.holding());
      if (v_ref == v_ref) {
        ASSERT_EQ(cc.reference(), v_ref);  // no ramp
      }
      ASSERT_EQ(cc.referenceRate(), 0.0);
    }
  }
}

TEST(CruiseController, StopCommandBelowTheHoldSpeedHoldsWithTheBrakeAndResetsTheIntegral) {
  const CruiseControlParams params = loadDefaultTruck().cruise;
  ASSERT_GT(params.hold_brake, 0.0);  // on by default
  CruiseController cc(params);
  cc.reset(0.4);  // a wound-up integral: without the hold it would push the truck (creep)
  const Pedals held = cc.update(0.0, 0.3, kDt);
  EXPECT_TRUE(cc.holding());
  EXPECT_EQ(held.throttle, 0.0);
  // The brake rises from the last command's (a throttle: none) at hold_brake_rate_per_s.
  const double rate = params.hold_brake_rate_per_s;
  ASSERT_GT(rate, 0.0);
  EXPECT_NEAR(held.brake, rate * kDt, 1e-15);
  EXPECT_EQ(cc.integral(), 0.0);
  // Rolling backwards is held too, and the hold persists at rest, at hold_brake once the ramp
  // has reached it (after hold_brake / rate seconds).
  EXPECT_NEAR(cc.update(0.0, -0.2, kDt).brake, 2.0 * rate * kDt, 1e-15);
  for (int k = 0; k < 100000; ++k) {
    const Pedals q = cc.update(0.0, 0.0, kDt);
    ASSERT_EQ(q.throttle, 0.0);
    ASSERT_NEAR(q.brake, std::min(params.hold_brake, (k + 3) * rate * kDt), 1e-12) << k;
  }
  EXPECT_EQ(cc.update(0.0, 0.0, kDt).brake, params.hold_brake);
  EXPECT_EQ(cc.integral(), 0.0);
  // Thresholds: a reference above the stop threshold, or a speed at the hold speed, is PI.
  CruiseController a(params), b(params);
  ThesisPi old_a(params), old_b(params);
  const Pedals pa = a.update(params.stop_reference_mps + 1e-9, 0.3, kDt);
  const Pedals oa = old_a.update(params.stop_reference_mps + 1e-9, 0.3, kDt);
  EXPECT_FALSE(a.holding());
  EXPECT_EQ(pa.brake, oa.brake);
  const Pedals pb = b.update(0.0, params.hold_speed_mps, kDt);
  const Pedals ob = old_b.update(0.0, params.hold_speed_mps, kDt);
  EXPECT_FALSE(b.holding());
  EXPECT_EQ(pb.brake, ob.brake);
  // Leaving the hold: the PI restarts from a zero integral.
  const Pedals go = cc.update(5.0, 0.0, kDt);
  EXPECT_FALSE(cc.holding());
  EXPECT_NEAR(go.throttle, params.kp_per_mps * 5.0 + params.ki_per_m * 5.0 * kDt, 1e-15);
}

// From a braking command the hold's pedal rises from that brake, not from zero, and with
// hold_brake_rate_per_s = 0 it steps to hold_brake at once (the first design).
TEST(CruiseController, HoldBrakeRisesFromTheLastBrakeOrStepsWithRateZero) {
  CruiseControlParams params = loadDefaultTruck().cruise;
  CruiseController cc(params);
  const Pedals braking = cc.update(0.0, 0.6, kDt);  // above the hold speed: the PI brakes
  ASSERT_FALSE(cc.holding());
  ASSERT_GT(braking.brake, 0.0);
  const Pedals held = cc.update(0.0, 0.3, kDt);
  ASSERT_TRUE(cc.holding());
  EXPECT_NEAR(held.brake,
              std::min(params.hold_brake, braking.brake + params.hold_brake_rate_per_s * kDt),
              1e-15);
  params.hold_brake_rate_per_s = 0.0;
  CruiseController step(params);
  step.update(0.0, 0.6, kDt);
  EXPECT_EQ(step.update(0.0, 0.3, kDt).brake, params.hold_brake);
}

TEST(CruiseController, HoldOffWithZeroHoldBrakeIsThePlainPi) {
  CruiseControlParams params = loadDefaultTruck().cruise;
  params.hold_brake = 0.0;
  CruiseController cc(params);
  ThesisPi old(params);
  cc.reset(0.1);
  old.reset(0.1);
  for (int k = 0; k < 5000; ++k) {
    const double v = 0.4 * std::exp(-k * 1e-3);
    const Pedals a = cc.update(0.0, v, kDt), b = old.update(0.0, v, kDt);
    ASSERT_EQ(a.throttle, b.throttle);
    ASSERT_EQ(a.brake, b.brake);
    ASSERT_FALSE(cc.holding());
  }
}

TEST(CruiseController, OutputsAndIntegralAreNeverDenormal) {
  CruiseControlParams params = loadDefaultTruck().cruise;
  params.hold_brake = 0.0;  // the plain PI, where tiny errors reach the outputs
  CruiseController cc(params);
  const double tiny = std::numeric_limits<double>::denorm_min() * 1e3;  // a denormal
  ASSERT_EQ(std::fpclassify(tiny), FP_SUBNORMAL);
  cc.reset(0.0);
  for (double e : {tiny, -tiny, 1e-300, -1e-300, 0.0}) {
    const Pedals p = cc.update(e, 0.0, kDt);
    EXPECT_NE(std::fpclassify(p.throttle), FP_SUBNORMAL) << e;
    EXPECT_NE(std::fpclassify(p.brake), FP_SUBNORMAL) << e;
    EXPECT_NE(std::fpclassify(cc.integral()), FP_SUBNORMAL) << e;
  }
  cc.reset(tiny);  // reset keeps the caller's value; the next update flushes it
  cc.update(0.0, 0.0, kDt);
  EXPECT_EQ(cc.integral(), 0.0);
}

TEST(CruiseController, SetPointRampMovesTheReferenceAtTheAccelerationLimits) {
  CruiseControlParams params = loadDefaultTruck().cruise;
  params.max_accel_mps2 = 0.5;
  params.max_decel_mps2 = 2.0;
  CruiseController cc(params);
  cc.reset(0.0);
  // Starts at the measured speed, then rises at 0.5 m/s^2 to the reference.
  cc.update(20.0, 5.0, kDt);
  EXPECT_NEAR(cc.reference(), 5.0 + 0.5 * kDt, 1e-12);
  EXPECT_NEAR(cc.referenceRate(), 0.5, 1e-9);
  int k = 1;
  while (cc.reference() < 20.0 && k < 100000) {
    cc.update(20.0, 5.0, kDt);
    ++k;
  }
  EXPECT_NEAR(k * kDt, 30.0, 2 * kDt);  // 15 m/s at 0.5 m/s^2
  EXPECT_EQ(cc.reference(), 20.0);
  cc.update(20.0, 5.0, kDt);
  EXPECT_EQ(cc.referenceRate(), 0.0);
  // Down at 2 m/s^2: 20 -> 10 m/s in 5 s.
  for (int j = 0; j < 2500; ++j) cc.update(10.0, 20.0, kDt);
  EXPECT_NEAR(cc.reference(), 15.0, 1e-9);
  EXPECT_NEAR(cc.referenceRate(), -2.0, 1e-9);
  // After reset the ramp restarts from the measured speed.
  cc.reset(0.0);
  cc.update(20.0, 12.0, kDt);
  EXPECT_NEAR(cc.reference(), 12.0 + 0.5 * kDt, 1e-12);
  // Only one direction limited: the other follows v_ref at once.
  CruiseControlParams up_only = params;
  up_only.max_decel_mps2 = 0.0;
  CruiseController u(up_only);
  u.update(20.0, 20.0, kDt);
  u.update(8.0, 20.0, kDt);
  EXPECT_EQ(u.reference(), 8.0);
  // Non-finite references never stick the ramp.
  u.update(INFINITY, 8.0, kDt);
  EXPECT_TRUE(std::isfinite(u.reference()));
  u.update(std::nan(""), 8.0, kDt);
  EXPECT_TRUE(std::isfinite(u.integral()));
}

TEST(CruiseController, FeedforwardIsAddedToThePiCommand) {
  const CruiseControlParams params = loadDefaultTruck().cruise;
  CruiseController a(params), b(params);
  // Zero feedforward: the four-argument update is the three-argument one, bit for bit.
  for (int k = 0; k < 1000; ++k) {
    const double v = 10.0 + std::sin(k * 0.01);
    const Pedals pa = a.update(10.5, v, kDt), pb = b.update(10.5, v, kDt, 0.0);
    ASSERT_EQ(pa.throttle, pb.throttle);
    ASSERT_EQ(pa.brake, pb.brake);
    ASSERT_EQ(a.integral(), b.integral());
  }
  CruiseController c(params);
  c.reset(0.0);
  EXPECT_DOUBLE_EQ(c.update(10.0, 10.0, kDt, 0.3).throttle, 0.3);  // e = 0: the feedforward
  EXPECT_DOUBLE_EQ(c.update(10.0, 10.0, kDt, -0.2).brake, 0.2);    // negative: brake
  EXPECT_DOUBLE_EQ(c.update(10.0, 10.0, kDt, std::nan("")).throttle, 0.0);  // NaN: none
  c.reset(0.01);
  const Pedals p = c.update(11.0, 10.0, 0.1, 0.3);
  EXPECT_NEAR(p.throttle, 0.3 + 0.05 * 1.0 + (0.01 + 0.0003 * 1.0 * 0.1), 1e-15);
  // Anti-windup sees the total: a feedforward that saturates the throttle freezes the integral.
  c.reset(0.0);
  for (int k = 0; k < 10000; ++k) c.update(12.0, 10.0, kDt, 0.95);
  EXPECT_EQ(c.integral(), 0.0);
}

// A longitudinal point-mass model of the thesis truck: rigid wheels (their inertia added to the
// mass), the quasi-static powertrain with one shift decision per step, air drag and rolling
// resistance (eq. 2.10, 2.12), level road. Independent of the four-wheel plant's tyres.
class PointMassTruck {
 public:
  explicit PointMassTruck(const VehicleParams& p) : p_(p), pt_(p.powertrain), r_(p.wheel.radius_m) {
    m_eff_ = p.chassis.mass_kg + 4.0 * p.wheel.inertia_kgm2 / (r_ * r_);
  }
  void reset(double v) {
    v_ = v;
    gear_ = pt_.matchingGear(v / r_);
  }
  double resistanceN(double v) const {
    const auto& c = p_.chassis;
    return 0.5 * c.drag_coefficient * c.frontal_area_m2 * c.air_density_kg_m3 * v * std::abs(v) +
           c.rolling_resistance_coeff * c.mass_kg * 9.81 * std::clamp(v / 0.1, -1.0, 1.0);
  }
  // The pedal that balances a force [N] through the powertrain (brake if negative) [-].
  double pedalFor(double force_n) const {
    const double torque = force_n * r_;
    if (torque >= 0.0) return pt_.throttleFor(gear_, v_ / r_, torque);
    return std::max(-1.0, torque / p_.powertrain.max_brake_torque_nm);
  }
  void step(const Pedals& u, double dt) {
    gear_ = pt_.selectGear(gear_, v_ / r_);
    const double drive = pt_.evaluate(gear_, v_ / r_, u.throttle).axle_torque_nm / r_;
    const double brake = v_ > 0.0 ? pt_.brakeTorqueNm(u.brake) / r_ : 0.0;
    v_ += dt * (drive - brake - resistanceN(v_)) / m_eff_;
  }
  double v() const { return v_; }
  double massEff() const { return m_eff_; }

 private:
  VehicleParams p_;
  Powertrain pt_;
  double r_, m_eff_ = 0.0, v_ = 0.0;
  int gear_ = 1;
};

// Time after which |v - v1| <= 0.5 m/s for the rest of the run, and the largest overshoot past
// v1 in the direction of the step.
struct StepResult {
  double settle_s = -1.0, overshoot_mps = 0.0;
};

StepResult runStep(const CruiseControlParams& cruise, bool feedforward, double v0, double v1,
                   double duration_s) {
  VehicleParams vp = loadDefaultTruck();
  vp.cruise = cruise;
  PointMassTruck truck(vp);
  truck.reset(v0);
  CruiseController cc(vp.cruise);
  // Steady start: the integral holds the resistance without feedforward, 0 with it.
  cc.reset(feedforward ? 0.0 : truck.pedalFor(truck.resistanceN(v0)));
  StepResult r;
  const int n = static_cast<int>(duration_s / kDt);
  for (int k = 1; k <= n; ++k) {
    const double v = truck.v();
    const double ff =
        feedforward ? truck.pedalFor(truck.resistanceN(v) + truck.massEff() * cc.referenceRate())
                    : 0.0;
    truck.step(cc.update(v1, v, kDt, ff), kDt);
    r.overshoot_mps = std::max(r.overshoot_mps, (truck.v() - v1) * (v1 > v0 ? 1.0 : -1.0));
    if (std::abs(truck.v() - v1) > 0.5)
      r.settle_s = -1.0;
    else if (r.settle_s < 0.0)
      r.settle_s = k * kDt;
  }
  return r;
}

TEST(CruiseController, RampAndFeedforwardTakeA5To20StepInTheTimeTheAccelerationLimitAllows) {
  CruiseControlParams cruise = loadDefaultTruck().cruise;
  cruise.max_accel_mps2 = 0.5;
  cruise.max_decel_mps2 = 1.0;
  const StepResult ramp = runStep(cruise, true, 5.0, 20.0, 90.0);
  // The ramp reaches 19.5 m/s after 29 s and 20 m/s after 30 s; the truck, which can accelerate
  // faster than 0.5 m/s^2 all the way (about 210 kW at 20 m/s of its 340 kW), follows it with
  // the small lag the feedforward leaves to the PI. One second either side covers that lag.
  EXPECT_GE(ramp.settle_s, 28.0);
  EXPECT_LE(ramp.settle_s, 31.0);
  EXPECT_LT(ramp.overshoot_mps, 0.5);
  // The thesis PI alone (kp = 0.05) needs far longer on the same truck.
  const StepResult pi = runStep(loadDefaultTruck().cruise, false, 5.0, 20.0, 90.0);
  EXPECT_TRUE(pi.settle_s < 0.0 || pi.settle_s > ramp.settle_s + 10.0) << pi.settle_s;
  // And down again, 20 -> 5 at 1 m/s^2: 15 s.
  const StepResult down = runStep(cruise, true, 20.0, 5.0, 60.0);
  EXPECT_LT(down.overshoot_mps, 0.5);
  EXPECT_GE(down.settle_s, 13.0);
  EXPECT_LE(down.settle_s, 16.0);
}

TEST(CruiseFile, NewKeysAreOptionalAndLoadedAndRangeChecked) {
  const CruiseControlParams d;
  const CruiseControlParams q = loadDefaultTruck().cruise;  // sets none of them
  EXPECT_EQ(q.stop_reference_mps, d.stop_reference_mps);
  EXPECT_EQ(q.hold_speed_mps, d.hold_speed_mps);
  EXPECT_EQ(q.hold_brake, d.hold_brake);
  EXPECT_EQ(q.max_accel_mps2, 0.0);
  EXPECT_EQ(q.max_decel_mps2, 0.0);
  VehicleParams v;
  ASSERT_EQ(loadTruckWith("cruise",
                          "  stop_reference_mps: 0.2\n  hold_speed_mps: 0.8\n  hold_brake: 0.3\n"
                          "  max_accel_mps2: 0.5\n  max_decel_mps2: 1.5\n",
                          &v),
            "");
  EXPECT_EQ(v.cruise.stop_reference_mps, 0.2);
  EXPECT_EQ(v.cruise.hold_speed_mps, 0.8);
  EXPECT_EQ(v.cruise.hold_brake, 0.3);
  EXPECT_EQ(v.cruise.max_accel_mps2, 0.5);
  EXPECT_EQ(v.cruise.max_decel_mps2, 1.5);
  const struct {
    const char* yaml;
    const char* field;
    const char* allowed;
  } cases[] = {
      {"  stop_reference_mps: -1\n", "cruise.stop_reference_mps", "[0, 5]"},
      {"  hold_speed_mps: 9\n", "cruise.hold_speed_mps", "[0, 5]"},
      {"  hold_brake: 1.5\n", "cruise.hold_brake", "[0, 1]"},
      {"  max_accel_mps2: -0.5\n", "cruise.max_accel_mps2", "[0, 10]"},
      {"  max_decel_mps2: 12\n", "cruise.max_decel_mps2", "[0, 10]"},
  };
  for (const auto& c : cases) {
    const std::string err = loadTruckWith("cruise", c.yaml);
    EXPECT_NE(err.find(c.field), std::string::npos) << c.yaml << " -> " << err;
    EXPECT_NE(err.find(c.allowed), std::string::npos) << c.yaml << " -> " << err;
  }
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

TEST_F(CruiseOnPlant, StopCommandBringsTheTruckToRestAndHoldsItWithoutCreep) {
  startAt(3.0);
  bool held = false;
  double held_s = 0.0, last_brake = 0.0;
  for (int k = 0; k < 15000; ++k) {
    plant.step(0.0, 0.0);
    held = held || plant.cruiseController().holding();
    if (held) {
      // The hold's brake rises at hold_brake_rate_per_s to hold_brake and stays there.
      const double brake = plant.diagnostics().brake;
      ASSERT_EQ(plant.diagnostics().throttle, 0.0) << "t=" << plant.time();
      ASSERT_LE(brake, params.cruise.hold_brake);
      ASSERT_GE(brake, last_brake - 1e-15);
      if (held_s > params.cruise.hold_brake / params.cruise.hold_brake_rate_per_s) {
        ASSERT_EQ(brake, params.cruise.hold_brake) << "t=" << plant.time();
      }
      last_brake = brake;
      held_s += plant.options().dt_s;
    }
  }
  ASSERT_TRUE(held);
  EXPECT_LT(std::abs(plant.state()[kVx]), 1e-3);
  const double x_rest = plant.state()[kX];
  for (int k = 0; k < 30000; ++k) {
    plant.step(0.0, 0.0);
    ASSERT_TRUE(plant.cruiseController().holding());
    ASSERT_EQ(plant.cruiseController().integral(), 0.0);
  }
  EXPECT_LT(std::abs(plant.state()[kX] - x_rest), 1e-3);  // no creep over 30 s
  EXPECT_LT(std::abs(plant.state()[kVx]), 1e-6);
}

}  // namespace
}  // namespace truckmpc::vehicle
