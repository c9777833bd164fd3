// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// The bicycle model against independent references: central finite differences for every
// Jacobian, linear bicycle theory for steady-state cornering and for the critical speed.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "truckmpc/vehicle/bicycle_model.hpp"
#include "truckmpc/vehicle/vehicle_file.hpp"

namespace truckmpc::vehicle {
namespace {

struct Variant {
  std::string name;
  BicycleOptions options;
};

std::vector<Variant> allVariants() {
  std::vector<Variant> out;
  for (auto h : {HeadingMode::kYawRateState, HeadingMode::kKinematic}) {
    for (auto i : {Integrator::kEuler, Integrator::kRk4}) {
      BicycleOptions o;
      o.heading = h;
      o.integrator = i;
      out.push_back({std::string(toString(h)) + "/" + toString(i), o});
    }
  }
  return out;
}

// Relative error of an analytic matrix against a finite-difference one, entry-wise scaled by
// the magnitude of the matrix (entries near zero are compared absolutely against that scale).
template <typename M>
double relativeError(const M& analytic, const M& fd) {
  const double scale = std::max(1.0, analytic.cwiseAbs().maxCoeff());
  return (analytic - fd).cwiseAbs().maxCoeff() / scale;
}

State randomState(std::mt19937& rng, double vmin, double vmax) {
  std::uniform_real_distribution<double> pos(-100, 100), ang(-3.0, 3.0), v(vmin, vmax),
      vy(-1.5, 1.5), r(-0.8, 0.8);
  State z;
  z << pos(rng), pos(rng), ang(rng), v(rng), vy(rng), r(rng);
  return z;
}

Input randomInput(std::mt19937& rng) {
  std::uniform_real_distribution<double> a(-2, 2), d(-0.7, 0.7);
  return Input(a(rng), d(rng));
}

class BicycleJacobians : public ::testing::TestWithParam<Variant> {};

TEST_P(BicycleJacobians, ContinuousAndDiscreteMatchCentralDifferences) {
  const BicycleModel model(loadDefaultTruck(), GetParam().options);
  std::mt19937 rng(20160601);
  double worst = 0.0;
  // Speeds from standstill through the low-speed blend (1-3 m/s) to 25 m/s (90 km/h).
  for (const auto& range : {std::pair{0.0, 1.0}, std::pair{1.0, 3.0}, std::pair{3.0, 25.0}}) {
    for (int trial = 0; trial < 200; ++trial) {
      const State z = randomState(rng, range.first, range.second);
      const Input u = randomInput(rng);
      StateMatrix A, Ad, Afd, Adfd;
      InputMatrix B, Bd, Bfd, Bdfd;
      model.jacobians(z, u, A, B);
      const double dt = 0.05;
      model.stepWithJacobians(z, u, dt, Ad, Bd);
      for (int j = 0; j < kNumStates; ++j) {
        const double h = 1e-6 * std::max(1.0, std::abs(z[j]));
        State zp = z, zm = z;
        zp[j] += h;
        zm[j] -= h;
        Afd.col(j) = (model.derivative(zp, u) - model.derivative(zm, u)) / (2 * h);
        Adfd.col(j) = (model.step(zp, u, dt) - model.step(zm, u, dt)) / (2 * h);
      }
      for (int j = 0; j < kNumInputs; ++j) {
        const double h = 1e-7;
        Input up = u, um = u;
        up[j] += h;
        um[j] -= h;
        Bfd.col(j) = (model.derivative(z, up) - model.derivative(z, um)) / (2 * h);
        Bdfd.col(j) = (model.step(z, up, dt) - model.step(z, um, dt)) / (2 * h);
      }
      const double e = std::max({relativeError(A, Afd), relativeError(B, Bfd),
                                 relativeError(Ad, Adfd), relativeError(Bd, Bdfd)});
      worst = std::max(worst, e);
      ASSERT_LT(e, 1e-6) << GetParam().name << " at z = " << z.transpose()
                         << ", u = " << u.transpose();
    }
  }
  RecordProperty("worst_relative_error", std::to_string(worst));
  std::printf("[%s] worst Jacobian relative error: %.3e\n", GetParam().name.c_str(), worst);
}

INSTANTIATE_TEST_SUITE_P(AllVariants, BicycleJacobians, ::testing::ValuesIn(allVariants()),
                         [](const auto& info) {
                           std::string n = info.param.name;
                           for (auto& ch : n)
                             ch = std::isalnum(static_cast<unsigned char>(ch)) ? ch : '_';
                           return n;
                         });

TEST(BicycleModel, StraightDrivingKeepsSpeed) {
  // Eq. 5.1 adds drag and rolling resistance to the drive force, so a = 0 keeps the speed.
  for (const auto& v : allVariants()) {
    const BicycleModel model(loadDefaultTruck(), v.options);
    State z = State::Zero();
    z[kVx] = 10.0;
    for (int i = 0; i < 1200; ++i) z = model.step(z, Input::Zero(), 0.05);
    EXPECT_NEAR(z[kVx], 10.0, 1e-9) << v.name;
    EXPECT_NEAR(z[kX], 600.0, 1e-6) << v.name;
    EXPECT_NEAR(z[kY], 0.0, 1e-12) << v.name;
  }
}

// Steady-state yaw rate of the linear bicycle: r = v delta / (L + K_us v^2).
TEST(BicycleModel, SteadyStateCorneringMatchesLinearTheory) {
  const auto params = loadDefaultTruck();
  // Euler: its fixed point is the continuous steady state f = 0, and the speed hold is exact.
  const BicycleModel model(params);
  const double L = params.chassis.wheelbase(), K = model.understeerGradient();
  const double delta = 0.001;  // small: the atan/cos nonlinearities are O(delta^2) relative
  for (double v : {5.0, 8.0, 10.0, 12.0}) {
    State z = State::Zero();
    z[kVx] = v;
    const Input u0(0.0, delta);
    for (int i = 0; i < 200000; ++i) {
      // Hold the speed: cancel the longitudinal side-force and v_y r terms.
      const Input u(-model.derivative(z, u0)[kVx], delta);
      z = model.step(z, u, 0.001);
    }
    const double r_theory = v * delta / (L + K * v * v);
    EXPECT_NEAR(z[kVx], v, 1e-9);
    EXPECT_NEAR(z[kYawRate] / r_theory, 1.0, 1e-3) << "v = " << v;
  }
}

TEST(BicycleModel, ThesisTyresOversteerWithCriticalSpeedNear14) {
  const auto params = loadDefaultTruck();
  const BicycleModel model(params);
  EXPECT_LT(model.understeerGradient(), 0.0);
  const double vcrit = model.criticalSpeed();
  EXPECT_NEAR(vcrit, 14.2, 0.05);
  // The linearised lateral dynamics (v_y, r) at delta = 0: the largest real part of their
  // eigenvalues crosses zero at the critical speed computed from the parameters.
  auto maxRealEig = [&](double v) {
    State z = State::Zero();
    z[kVx] = v;
    StateMatrix A;
    InputMatrix B;
    model.jacobians(z, Input::Zero(), A, B);
    const Eigen::Matrix2d lat = A.block<2, 2>(kVy, kVy);
    return Eigen::EigenSolver<Eigen::Matrix2d>(lat).eigenvalues().real().maxCoeff();
  };
  EXPECT_LT(maxRealEig(0.99 * vcrit), 0.0);
  EXPECT_GT(maxRealEig(1.01 * vcrit), 0.0);
  double lo = 5.0, hi = 25.0;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (maxRealEig(mid) < 0.0 ? lo : hi) = mid;
  }
  EXPECT_NEAR(lo / vcrit, 1.0, 1e-9);
}

TEST(BicycleModel, KinematicHeadingFollowsSteeringGeometry) {
  BicycleOptions o;
  o.heading = HeadingMode::kKinematic;
  const auto params = loadDefaultTruck();
  const BicycleModel model(params, o);
  State z = State::Zero();
  z[kVx] = 10.0;
  z[kYawRate] = 0.3;  // the yaw-rate state does not feed the heading in this variant
  const Input u(0.0, 0.1);
  EXPECT_NEAR(model.derivative(z, u)[kPsi], 10.0 * std::tan(0.1) / params.chassis.wheelbase(),
              1e-14);
  const BicycleModel consistent(params);
  EXPECT_DOUBLE_EQ(consistent.derivative(z, u)[kPsi], 0.3);
}

// At walking pace the model is the kinematic bicycle: at full lock its CoG circles at the radius
// ChassisParams::kinematicCogCurvature gives (the circle through three points of the integrated
// path, a third of a lap apart), not at the rear axle's L / tan(delta), 12 % smaller.
TEST(BicycleModel, FullLockCircleOfTheCogMatchesKinematicCogCurvature) {
  const auto params = loadDefaultTruck();
  BicycleOptions o;
  o.integrator = Integrator::kRk4;
  const BicycleModel model(params, o);
  const double delta = 0.7, v = 0.5, dt = 0.01;
  State z = State::Zero();
  z[kVx] = v;
  const Input u(0.0, delta);
  for (int i = 0; i < 1000; ++i) z = model.step(z, u, dt);  // 10 s: the 0.1 s relaxation is over
  const double radius = 1.0 / params.chassis.kinematicCogCurvature(delta);
  const int third = static_cast<int>(2.0 * 3.14159265358979 * radius / v / dt / 3.0);
  Eigen::Vector2d p[3];
  for (auto& pk : p) {
    pk = {z[kX], z[kY]};
    for (int i = 0; i < third; ++i) z = model.step(z, u, dt);
  }
  const double a = (p[1] - p[0]).norm(), b = (p[2] - p[1]).norm(), c = (p[0] - p[2]).norm();
  const Eigen::Vector2d e1 = p[1] - p[0], e2 = p[2] - p[0];
  const double area2 = std::abs(e1.x() * e2.y() - e1.y() * e2.x());
  const double circumradius = a * b * c / (2.0 * area2);
  EXPECT_NEAR(circumradius, radius, 1e-4 * radius);
  EXPECT_GT(radius, 1.1 * params.chassis.wheelbase() / std::tan(delta));
}

TEST(BicycleModel, FiniteAndKinematicAtStandstillAndReverse) {
  const auto params = loadDefaultTruck();
  const BicycleModel model(params);
  for (double v : {0.0, 1e-9, -1.0, 0.5}) {
    State z = State::Zero();
    z[kVx] = v;
    StateMatrix A;
    InputMatrix B;
    model.jacobians(z, Input(1.0, 0.7), A, B);
    EXPECT_TRUE(model.derivative(z, Input(1.0, 0.7)).allFinite());
    EXPECT_TRUE(A.allFinite() && B.allFinite());
  }
  // Below the blend, v_y and r settle at the kinematic bicycle's values.
  State z = State::Zero();
  z[kVx] = 0.5;
  const double delta = 0.4;
  for (int i = 0; i < 400; ++i) z = model.step(z, Input(0.0, delta), 0.005);
  const double L = params.chassis.wheelbase();
  EXPECT_NEAR(z[kYawRate], z[kVx] * std::tan(delta) / L, 1e-6);
  EXPECT_NEAR(z[kVy], z[kVx] * params.chassis.lr_m * std::tan(delta) / L, 1e-6);
  // Pulling away from standstill at full lock stays finite and sensible.
  z = State::Zero();
  for (int i = 0; i < 2000; ++i) {
    z = model.step(z, Input(1.0, 0.7), 0.005);
    ASSERT_TRUE(z.allFinite());
  }
  // Full lock scrubs speed through the front side force (the -2 F_cf sin(delta) term).
  EXPECT_GT(z[kVx], 1.0);
  EXPECT_LT(z[kVx], 10.0);
  EXPECT_GT(z[kYawRate], 0.0);
}

TEST(BicycleModel, Rk4IsFourthOrderEulerFirstOrder) {
  const auto params = loadDefaultTruck();
  State z0 = State::Zero();
  z0[kVx] = 10.0;
  const Input u(0.3, 0.05);
  auto run = [&](Integrator integ, int n) {
    BicycleOptions o;
    o.integrator = integ;
    const BicycleModel m(params, o);
    State z = z0;
    for (int i = 0; i < n; ++i) z = m.step(z, u, 1.0 / n);
    return z;
  };
  BicycleOptions fine;
  fine.integrator = Integrator::kRk4;
  const State exact = run(Integrator::kRk4, 4000);
  const double e1 = (run(Integrator::kRk4, 20) - exact).norm(),
               e2 = (run(Integrator::kRk4, 40) - exact).norm();
  EXPECT_NEAR(std::log2(e1 / e2), 4.0, 0.3);
  const double f1 = (run(Integrator::kEuler, 200) - exact).norm(),
               f2 = (run(Integrator::kEuler, 400) - exact).norm();
  EXPECT_NEAR(std::log2(f1 / f2), 1.0, 0.1);
}

TEST(BicycleModel, BadOptionsAreRejectedByName) {
  BicycleOptions o;
  o.blend_high_mps = 0.5;
  try {
    BicycleModel m(loadDefaultTruck(), o);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("blend_high_mps"), std::string::npos);
  }
}

}  // namespace
}  // namespace truckmpc::vehicle
