// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// The EKF of truckmpc/sim/estimator.hpp against independent truth: the closed-form steady state
// of a scalar random-walk Kalman filter, the batch least-squares solution of a linear case, the
// chi-square distribution of its innovations on a truth that follows its model, the gyro bias
// learnt from positions alone, and non-finite or outlying measurements skipped. The dynamic EKF:
// its transition Jacobians against central differences, its innovations on a truth that
// follows its model, steady-state cornering against the linear single-track closed form, no
// allocation per step, non-finite inputs.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include <Eigen/Dense>

#include "sim/detail/kalman_update.hpp"
#include "support/alloc_counter.hpp"
#include "truckmpc/sim/estimator.hpp"
#include "truckmpc/vehicle/bicycle_model.hpp"
#include "truckmpc/vehicle/vehicle_file.hpp"

namespace truckmpc::sim {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

// Settings under which the filter is linear: heading exactly known and fixed (no gyro noise,
// no bias, zero heading prior), so X and Y are random walks driven by the wheel speed.
EkfSettings linearSettings() {
  EkfSettings s;
  s.gnss_position_std_m = 0.4;
  s.wheel_speed_std_mps = 0.05;
  s.gyro_std_rad_s = 0.0;
  s.gyro_bias_walk_rad_s_sqrt_s = 0.0;
  s.gyro_bias_prior_std_rad_s = 0.0;
  s.wheel_gain_prior_std = 0.0;
  s.wheel_gain_walk_sqrt_s = 0.0;
  s.model_position_std_m_sqrt_s = 0.03;
  s.lr_m = 2.0;
  return s;
}

TEST(Ekf, SteadyStateMatchesTheScalarRandomWalkClosedForm) {
  const EkfSettings s = linearSettings();
  Ekf ekf(s);
  ASSERT_TRUE(ekf.initialise(0.0, 0.0, 0.0, 0.0));
  const double dt = 0.01, v = 10.0;
  const int per_fix = 10;  // odometry at 100 Hz, GNSS at 10 Hz
  double x_true = 0.0;
  // The error of P contracts by (1 - K)^2 ~ 0.95 per fix here: 3000 fixes reach the fixed point
  // to rounding.
  for (int cycle = 0; cycle < 3000; ++cycle) {
    for (int i = 0; i < per_fix; ++i) {
      ekf.predict({v, 0.0}, dt);
      x_true += v * dt;
    }
    ekf.updatePosition(x_true, 0.0);
  }
  // Random walk x+ = x + w, Var w = Q per fix, measured with variance R: the steady prior
  // variance solves P^2 - Q P - Q R = 0 (Riccati), P = (Q + sqrt(Q^2 + 4 Q R)) / 2, and the
  // posterior is P R / (P + R).
  const double r = s.gnss_position_std_m * s.gnss_position_std_m;
  const double qm = s.model_position_std_m_sqrt_s * s.model_position_std_m_sqrt_s * dt;
  for (int axis : {0, 1}) {
    const double q =
        per_fix * (qm + (axis == 0 ? dt * dt * s.wheel_speed_std_mps * s.wheel_speed_std_mps : 0));
    const double prior = 0.5 * (q + std::sqrt(q * q + 4.0 * q * r));
    const double post = prior * r / (prior + r);
    EXPECT_NEAR(ekf.covariance()(axis, axis), post, 1e-12 * post) << "axis " << axis;
  }
  // The gain applied to an innovation is the closed form's K = P / (P + R).
  const double q = per_fix * (qm + dt * dt * s.wheel_speed_std_mps * s.wheel_speed_std_mps);
  const double prior = 0.5 * (q + std::sqrt(q * q + 4.0 * q * r));
  for (int i = 0; i < per_fix; ++i) ekf.predict({v, 0.0}, dt);
  const double before = ekf.mean()[Ekf::kEx];
  ASSERT_EQ(ekf.updatePosition(before + 0.5, ekf.mean()[Ekf::kEy]), UpdateOutcome::kAccepted);
  EXPECT_NEAR(ekf.mean()[Ekf::kEx] - before, 0.5 * prior / (prior + r), 1e-12);
}

TEST(Ekf, LinearCaseEqualsTheBatchLeastSquaresSolution) {
  // Heading fixed, no process noise: X_k = X_0 + c w t_k, the gain c unknown with prior N(1,
  // sigma_c^2). The filter's final estimate must equal the minimiser of
  //   (X_0 - z_0)^2 / R + (c - 1)^2 / sigma_c^2 + sum_k (z_k - X_0 - c w t_k)^2 / R,
  // solved here by its normal equations (the first fix initialises the filter: X_0 = z_0, P = R).
  EkfSettings s = linearSettings();
  s.wheel_speed_std_mps = 0.0;
  s.model_position_std_m_sqrt_s = 0.0;
  s.wheel_gain_prior_std = 0.05;
  s.gate_probability = 1.0 - 1e-9;  // a linear Gaussian case: no outliers to reject
  const double w = 8.0, c_true = 0.97, dt = 0.05, x0_true = 3.0, r = 0.16;
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n(0.0, std::sqrt(r));
  Ekf ekf(s);
  Eigen::Matrix2d normal = Eigen::Matrix2d::Zero();
  Eigen::Vector2d rhs = Eigen::Vector2d::Zero();
  const double z0 = x0_true + n(rng);
  ASSERT_TRUE(ekf.initialise(z0, 0.0, 0.0, 0.0));
  normal(0, 0) += 1.0 / r;
  rhs[0] += z0 / r;
  const double prior_c = 1.0 / (s.wheel_gain_prior_std * s.wheel_gain_prior_std);
  normal(1, 1) += prior_c;
  rhs[1] += prior_c;
  double t = 0.0;
  for (int k = 1; k <= 200; ++k) {
    ekf.predict({w, 0.0}, dt);
    t += dt;
    const double z = x0_true + c_true * w * t + n(rng);
    ASSERT_EQ(ekf.updatePosition(z, 0.0), UpdateOutcome::kAccepted);
    const Eigen::Vector2d a(1.0, w * t);
    normal += a * a.transpose() / r;
    rhs += a * z / r;
  }
  const Eigen::Vector2d theta = normal.ldlt().solve(rhs);  // (X_0, c)
  const Eigen::Matrix2d cov = normal.inverse();
  const Eigen::Vector2d map(1.0, w * t);  // X_N = X_0 + c w t_N
  EXPECT_NEAR(ekf.mean()[Ekf::kEgain], theta[1], 1e-9);
  EXPECT_NEAR(ekf.mean()[Ekf::kEx], map.dot(theta), 1e-9);
  EXPECT_NEAR(ekf.covariance()(Ekf::kEgain, Ekf::kEgain), cov(1, 1), 1e-9 * cov(1, 1));
  EXPECT_NEAR(ekf.covariance()(Ekf::kEx, Ekf::kEx), map.dot(cov * map), 1e-9 * cov(0, 0));
}

// A truth that follows the filter's process model exactly: a kinematic truck on a weaving
// path, the odometry held over each interval and sampled at its end, the model's position noise
// added, a constant wheel-speed scale error and a bias that walks.
struct Truth {
  State z = State::Zero();
  double lr = 2.0;
  void advance(double t_end, double dt, double qm, std::mt19937_64& rng) {
    std::normal_distribution<double> n(0.0, 1.0);
    const double v = 10.0 + 2.0 * std::sin(0.05 * t_end), r = 0.08 * std::sin(0.3 * t_end);
    const double vy = lr * r, pm = z[kPsi] + 0.5 * r * dt;
    z[kX] += dt * (v * std::cos(pm) - vy * std::sin(pm)) + qm * std::sqrt(dt) * n(rng);
    z[kY] += dt * (v * std::sin(pm) + vy * std::cos(pm)) + qm * std::sqrt(dt) * n(rng);
    z[kPsi] = wrapAngle(z[kPsi] + r * dt);
    z[kVx] = v;
    z[kVy] = vy;
    z[kYawRate] = r;
  }
};

// E[X | X <= g] for X chi-square with 2 or 1 degrees of freedom (the gate truncates the NIS).
double truncatedChiSquareMean(int dof, double p) {
  if (dof == 2) {
    const double g = -2.0 * std::log(1.0 - p);
    return 2.0 * (1.0 - std::exp(-0.5 * g) * (1.0 + 0.5 * g)) / p;
  }
  // 1 dof: X = N^2, E[N^2 1{|N| <= a}] = P(|N| <= a) - 2 a phi(a), with P(|N| <= a) = p.
  double lo = 0.0, hi = 10.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (std::erf(mid / std::sqrt(2.0)) < p ? lo : hi) = mid;
  }
  const double a = 0.5 * (lo + hi);
  const double phi = std::exp(-0.5 * a * a) / std::sqrt(2.0 * 3.14159265358979323846);
  return (p - 2.0 * a * phi) / p;
}

TEST(Ekf, InnovationsAreChiSquareOnATruthThatFollowsTheModel) {
  SensorSpec spec;
  spec.gnss_heading_std_rad = 0.01;
  spec.gyro_bias_walk_rad_s_sqrt_s = 1e-4;
  const double sigma_p = 0.3, dt = 1.0 / spec.imu_rate_hz;
  EkfSettings s;
  s.gnss_position_std_m = sigma_p;
  s.gnss_heading_std_rad = spec.gnss_heading_std_rad;
  s.wheel_speed_std_mps = spec.wheel_speed_std_mps;
  s.gyro_std_rad_s = spec.gyro_std_rad_s;
  s.gyro_bias_walk_rad_s_sqrt_s = spec.gyro_bias_walk_rad_s_sqrt_s;
  s.wheel_gain_walk_sqrt_s = 0.0;  // the truth's scale error is constant
  s.lr_m = 2.0;
  Truth truth;
  truth.lr = s.lr_m;
  std::mt19937_64 rng(11);
  SimulatedSensors sensors(spec, sigma_p, 12);
  Ekf ekf(s);
  truth.advance(0.0, 0.0, 0.0, rng);
  const GnssFix first = sensors.gnss(truth.z);
  ekf.predict(sensors.odometry(truth.z, 0.0), 0.0);
  ASSERT_TRUE(ekf.initialise(first.x_m, first.y_m, first.heading_rad, spec.gnss_heading_std_rad));
  const int fixes = 6000;  // 600 s at 10 Hz
  double t = 0.0;
  for (int k = 0; k < fixes; ++k) {
    for (int i = 0; i < 10; ++i) {
      t += dt;
      truth.advance(t, dt, s.model_position_std_m_sqrt_s, rng);
      ekf.predict(sensors.odometry(truth.z, dt), dt);
    }
    const GnssFix f = sensors.gnss(truth.z);
    ekf.updatePosition(f.x_m, f.y_m);
    ekf.updateHeading(f.heading_rad);
  }
  // The innovations of a consistent filter are white, NIS ~ chi-square(m) truncated by the gate:
  // the mean of N of them has standard deviation sqrt(2 m / N); a 99.9 % band is 3.29 of it.
  for (const InnovationStats* st : {&ekf.positionStats(), &ekf.headingStats()}) {
    const int m = st->dim;
    const int n = st->accepted;
    EXPECT_GE(n, static_cast<int>(0.995 * fixes));
    const double band = 3.29 * std::sqrt(2.0 * m / n);
    EXPECT_NEAR(st->nisMean(), truncatedChiSquareMean(m, s.gate_probability), band) << "dim " << m;
    // Zero-mean innovations: each component's mean within 3.29 standard errors.
    for (int i = 0; i < m; ++i) {
      EXPECT_NEAR(st->mean(i), 0.0, 3.29 * st->stddev(i) / std::sqrt(n)) << "dim " << m;
    }
  }
}

TEST(Ekf, LearnsTheGyroBiasAndTheWheelScaleFromPositionsAlone) {
  // Straight at 10 m/s, GNSS position only (sigma 0.5 m, no heading): a bias turns the
  // dead-reckoned heading, the positions show the drift. The filter starts at b = 0 (prior
  // 0.01 rad/s, twice the true bias) and c = 1 (truth 1 / 1.01).
  SensorSpec spec;
  spec.gyro_bias_rad_s = 0.005;
  spec.gyro_bias_walk_rad_s_sqrt_s = 0.0;
  EkfSettings s;
  s.gnss_position_std_m = 0.5;
  s.lr_m = 2.0;
  Ekf ekf(s);
  SimulatedSensors sensors(spec, s.gnss_position_std_m, 3);
  State z = State::Zero();
  z[kVx] = 10.0;
  const double dt = 0.01;
  ekf.predict(sensors.odometry(z, 0.0), 0.0);
  const GnssFix f0 = sensors.gnss(z);
  ASSERT_TRUE(ekf.initialise(f0.x_m, f0.y_m, 0.0, spec.map_heading_std_rad));
  const double prior_std = std::sqrt(ekf.covariance()(Ekf::kEbias, Ekf::kEbias));
  for (int k = 0; k < 1200; ++k) {  // 120 s
    for (int i = 0; i < 10; ++i) {
      z[kX] += z[kVx] * dt;
      ekf.predict(sensors.odometry(z, dt), dt);
    }
    const GnssFix f = sensors.gnss(z);
    ekf.updatePosition(f.x_m, f.y_m);
  }
  const double b_std = std::sqrt(ekf.covariance()(Ekf::kEbias, Ekf::kEbias));
  const double b_err = ekf.mean()[Ekf::kEbias] - sensors.gyroBias();
  // Consistent (within 3.29 of its own sigma), and learnt: the uncertainty fell to a fifth of
  // the bias itself, from twice it.
  EXPECT_LE(std::abs(b_err), 3.29 * b_std);
  EXPECT_LE(b_std, 0.2 * spec.gyro_bias_rad_s);
  EXPECT_LT(b_std, 0.1 * prior_std);
  const double c_std = std::sqrt(ekf.covariance()(Ekf::kEgain, Ekf::kEgain));
  EXPECT_LE(std::abs(ekf.mean()[Ekf::kEgain] - 1.0 / 1.01), 3.29 * c_std);
  EXPECT_LE(c_std, 0.2 * 0.01);  // the 1 % scale error resolved
}

TEST(Ekf, NonFiniteMeasurementsAreSkippedNotPropagated) {
  EkfSettings s;
  s.gnss_position_std_m = 0.3;
  s.gnss_heading_std_rad = 0.02;
  s.lr_m = 2.0;
  Ekf ekf(s);
  EXPECT_FALSE(ekf.initialise(kNan, 0.0, 0.0, 0.05));
  EXPECT_FALSE(ekf.initialised());
  ASSERT_TRUE(ekf.initialise(1.0, 2.0, 0.1, 0.05));
  ekf.predict({10.0, 0.01}, 0.01);
  const Ekf::Vector x = ekf.mean();
  const Ekf::Matrix p = ekf.covariance();
  EXPECT_EQ(ekf.updatePosition(kNan, 2.0), UpdateOutcome::kSkippedNonFinite);
  EXPECT_EQ(ekf.updatePosition(1.0, std::numeric_limits<double>::infinity()),
            UpdateOutcome::kSkippedNonFinite);
  EXPECT_EQ(ekf.updateHeading(kNan), UpdateOutcome::kSkippedNonFinite);
  EXPECT_EQ(ekf.mean(), x);
  EXPECT_EQ(ekf.covariance(), p);
  EXPECT_EQ(ekf.positionStats().skipped_nonfinite, 2);
  EXPECT_EQ(ekf.headingStats().skipped_nonfinite, 1);
  EXPECT_EQ(ekf.positionStats().accepted, 0);

  // A non-finite odometry value is replaced by its last finite one: the same propagation as
  // with that sample, and a finite state.
  Ekf held = ekf;
  ekf.predict({kNan, kNan}, 0.01);
  held.predict({10.0, 0.01}, 0.01);
  EXPECT_EQ(ekf.mean(), held.mean());
  EXPECT_EQ(ekf.covariance(), held.covariance());
  EXPECT_EQ(ekf.skippedOdometry(), 2);
  EXPECT_TRUE(ekf.mean().allFinite());
  EXPECT_TRUE(ekf.vehicleState().allFinite());
}

TEST(Ekf, AnOutlierIsRejectedAndAPersistentJumpReinitialises) {
  EkfSettings s;
  s.gnss_position_std_m = 0.3;
  s.lr_m = 2.0;
  s.max_consecutive_rejections = 3;
  Ekf ekf(s);
  ASSERT_TRUE(ekf.initialise(0.0, 0.0, 0.0, 0.02));
  ekf.predict({10.0, 0.0}, 0.1);
  const Ekf::Vector x = ekf.mean();
  // 50 m off: NIS in the thousands, far beyond the 99.9 % gate of 13.8.
  EXPECT_EQ(ekf.updatePosition(51.0, 0.0), UpdateOutcome::kRejected);
  EXPECT_EQ(ekf.mean(), x);
  EXPECT_GT(ekf.lastNis(), 1000.0);
  EXPECT_EQ(ekf.updatePosition(51.0, 0.0), UpdateOutcome::kRejected);
  EXPECT_EQ(ekf.updatePosition(51.0, 0.0), UpdateOutcome::kReset);
  EXPECT_DOUBLE_EQ(ekf.mean()[Ekf::kEx], 51.0);
  EXPECT_DOUBLE_EQ(ekf.covariance()(Ekf::kEx, Ekf::kEx), 0.09);
  EXPECT_EQ(ekf.positionStats().rejected, 3);
  EXPECT_EQ(ekf.positionStats().resets, 1);
  // Near the estimate again: accepted.
  EXPECT_EQ(ekf.updatePosition(51.1, 0.05), UpdateOutcome::kAccepted);
}

// A covariance that is no longer positive definite makes the innovation covariance fail its
// Cholesky factorisation. That is a rejection like a gated one and counts towards the reset,
// the only way out: after max_rejections such updates the filter resets, and the next update is
// accepted. (The failed factorisation used to leave the run of rejections at 0, so the filter
// rejected every update for the rest of the run.)
TEST(KalmanUpdate, AFailedFactorisationCountsTowardsTheReset) {
  Eigen::Vector2d x(1.0, 2.0);
  Eigen::Matrix2d p = Eigen::Vector2d(-10.0, 1.0).asDiagonal();  // broken: S = -10 + 0.01
  const Eigen::Matrix<double, 1, 1> nu(0.5), r(0.01);
  Eigen::Matrix<double, 1, 2> h;
  h << 1.0, 0.0;
  InnovationStats stats;
  int in_a_row = 0;
  double last_nis = 0.0;
  const detail::SensorChannel c{9.0, 3, stats, in_a_row, last_nis};
  int resets = 0;
  auto reset = [&] {
    x[0] += nu[0];
    p = Eigen::Matrix2d::Identity();
    ++resets;
  };
  auto update = [&] { return detail::gatedUpdate<2, 1>(x, p, nu, h, r, 1, c, reset); };
  EXPECT_EQ(update(), UpdateOutcome::kRejected);
  EXPECT_EQ(update(), UpdateOutcome::kRejected);
  EXPECT_EQ(update(), UpdateOutcome::kReset);
  EXPECT_EQ(resets, 1);
  EXPECT_EQ(stats.resets, 1);
  EXPECT_EQ(stats.rejected, 3);
  EXPECT_EQ(update(), UpdateOutcome::kAccepted);
}

TEST(EkfSettings, RejectsBadValuesNamingTheField) {
  EkfSettings s;
  s.gnss_position_std_m = 0.0;
  try {
    Ekf ekf(s);
    FAIL() << "accepted gnss_position_std_m = 0";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("gnss_position_std_m"), std::string::npos) << e.what();
  }
  SensorSpec spec;
  spec.imu_rate_hz = kNan;
  try {
    spec.validate();
    FAIL() << "accepted imu_rate_hz = nan";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("sensors.imu_rate_hz"), std::string::npos) << e.what();
  }
}

// ---- The dynamic EKF (single-track process model).

const vehicle::BicycleModel& thesisModel() {
  static const vehicle::BicycleModel m(vehicle::loadDefaultTruck());  // table 5.1 tyres
  return m;
}

DynamicEkfSettings dynamicSettings(double sigma_p) {
  DynamicEkfSettings d;
  d.base.gnss_position_std_m = sigma_p;
  return d;
}

TEST(DynamicEkf, TransitionJacobiansMatchCentralDifferences) {
  const DynamicEkf ekf(thesisModel(), dynamicSettings(0.3));
  using V = DynamicEkf::Vector;
  using M = DynamicEkf::Matrix;
  struct Case {
    V x;
    double w, steer;
  };
  // Dynamic (10, 20 m/s), in the low-speed blend (2 m/s) and kinematic (0.5 m/s) regimes;
  // 0.01 s (the IMU) and 0.05 s (several sub-steps at stiff speeds).
  const Case cases[] = {
      {(V() << 1.0, -2.0, 0.3, 0.05, 0.04, 0.003, 0.99).finished(), 10.0, 0.02},
      {(V() << 0.0, 0.0, -2.8, -0.2, -0.1, -0.004, 1.01).finished(), 20.0, -0.05},
      {(V() << 5.0, 3.0, 1.2, 0.02, 0.08, 0.0, 1.0).finished(), 2.0, 0.2},
      {(V() << 5.0, 3.0, 1.2, 0.01, 0.03, 0.0, 1.0).finished(), 0.5, 0.3},
  };
  M f_dummy;
  V l_dummy;
  for (const Case& c : cases) {
    for (double dt : {0.01, 0.05}) {
      M f;
      V l;
      const V x1 = ekf.transition(c.x, c.w, c.steer, dt, f, l);
      ASSERT_TRUE(x1.allFinite());
      for (int j = 0; j < DynamicEkf::kN; ++j) {
        const double h = 1e-6 * std::max(1.0, std::abs(c.x[j]));
        V xp = c.x, xm = c.x;
        xp[j] += h;
        xm[j] -= h;
        V d = ekf.transition(xp, c.w, c.steer, dt, f_dummy, l_dummy) -
              ekf.transition(xm, c.w, c.steer, dt, f_dummy, l_dummy);
        d[DynamicEkf::kEpsi] = wrapAngle(d[DynamicEkf::kEpsi]);
        d /= 2.0 * h;
        for (int i = 0; i < DynamicEkf::kN; ++i) {
          // Central differences: truncation O(h^2) and rounding O(eps |x| / h) ~ 1e-10.
          EXPECT_NEAR(f(i, j), d[i], 1e-6 * std::max(1.0, std::abs(d[i])))
              << "d x" << i << " / d x" << j << " at v " << c.w << ", dt " << dt;
        }
      }
      const double hw = 1e-6 * std::max(1.0, c.w);
      V dl = ekf.transition(c.x, c.w + hw, c.steer, dt, f_dummy, l_dummy) -
             ekf.transition(c.x, c.w - hw, c.steer, dt, f_dummy, l_dummy);
      dl[DynamicEkf::kEpsi] = wrapAngle(dl[DynamicEkf::kEpsi]);
      dl /= 2.0 * hw;
      for (int i = 0; i < DynamicEkf::kN; ++i) {
        EXPECT_NEAR(l[i], dl[i], 1e-6 * std::max(1.0, std::abs(dl[i])))
            << "d x" << i << " / d w at v " << c.w << ", dt " << dt;
      }
    }
  }
}

// A truth that follows the dynamic filter's process model: the controller's bicycle model
// (RK4 at 1 ms; the filter integrates by Euler at the odometry rate) under a weaving steering
// input, with the model's white noise added to v_y, r and the position every sample interval.
struct DynamicTruth {
  State z = (State() << 0.0, 0.0, 0.0, 10.0, 0.0, 0.0).finished();
  double steer = 0.0;
  void advance(double t_end, double dt, const DynamicEkfSettings& d, std::mt19937_64& rng) {
    std::normal_distribution<double> n(0.0, 1.0);
    const Input u(0.2 * std::cos(0.05 * t_end), steer);
    const int sub = 10;
    for (int i = 0; i < sub; ++i) z = thesisModel().step(z, u, dt / sub);
    const double sq = std::sqrt(dt);
    z[kX] += d.base.model_position_std_m_sqrt_s * sq * n(rng);
    z[kY] += d.base.model_position_std_m_sqrt_s * sq * n(rng);
    z[kVy] += d.lateral_speed_std_mps_sqrt_s * sq * n(rng);
    z[kYawRate] += d.yaw_rate_std_rad_s_sqrt_s * sq * n(rng);
    steer = 0.02 * std::sin(0.4 * t_end);  // the next interval's
  }
};

TEST(DynamicEkf, InnovationsAreChiSquareOnATruthThatFollowsTheModel) {
  SensorSpec spec;
  spec.gnss_heading_std_rad = 0.01;
  spec.gyro_bias_walk_rad_s_sqrt_s = 1e-4;
  const double sigma_p = 0.3, dt = 1.0 / spec.imu_rate_hz;
  DynamicEkfSettings d = dynamicSettings(sigma_p);
  d.base.gnss_heading_std_rad = spec.gnss_heading_std_rad;
  d.base.gyro_bias_walk_rad_s_sqrt_s = spec.gyro_bias_walk_rad_s_sqrt_s;
  d.base.wheel_gain_walk_sqrt_s = 0.0;  // the truth's scale error is constant
  DynamicTruth truth;
  std::mt19937_64 rng(21);
  SimulatedSensors sensors(spec, sigma_p, 22);
  DynamicEkf ekf(thesisModel(), d);
  const OdometrySample o0 = sensors.odometry(truth.z, 0.0);
  ekf.updateGyro(o0.gyro_rad_s);
  ekf.predict(o0.wheel_speed_mps, truth.steer, 0.0);
  const GnssFix first = sensors.gnss(truth.z);
  ASSERT_TRUE(ekf.initialise(first.x_m, first.y_m, first.heading_rad, spec.gnss_heading_std_rad));
  const int fixes = 6000;  // 600 s at 10 Hz
  double t = 0.0;
  for (int k = 0; k < fixes; ++k) {
    for (int i = 0; i < 10; ++i) {
      const double steer = truth.steer;  // applied over the interval
      t += dt;
      truth.advance(t, dt, d, rng);
      const OdometrySample o = sensors.odometry(truth.z, dt);
      ekf.predict(o.wheel_speed_mps, steer, dt);
      ekf.updateGyro(o.gyro_rad_s);
    }
    const GnssFix f = sensors.gnss(truth.z);
    ekf.updatePosition(f.x_m, f.y_m);
    ekf.updateHeading(f.heading_rad);
  }
  const InnovationStats* gyro = &ekf.gyroStats();
  for (const InnovationStats* st : {&ekf.positionStats(), &ekf.headingStats(), gyro}) {
    const int m = st->dim;
    const int n = st->accepted;
    EXPECT_GE(n, static_cast<int>(0.995 * (st == gyro ? 10 * fixes : fixes)));
    const double band = 3.29 * std::sqrt(2.0 * m / n);
    EXPECT_NEAR(st->nisMean(), truncatedChiSquareMean(m, d.base.gate_probability), band)
        << "dim " << m << ", n " << n;
    for (int i = 0; i < m; ++i) {
      EXPECT_NEAR(st->mean(i), 0.0, 3.29 * st->stddev(i) / std::sqrt(n)) << "dim " << m;
    }
  }
  // The states the kinematic EKF does not have: v_y and r near the truth, within 3.29 sigma.
  const auto& x = ekf.mean();
  const auto& p = ekf.covariance();
  EXPECT_NEAR(x[DynamicEkf::kEvy], truth.z[kVy], 3.29 * std::sqrt(p(3, 3)));
  EXPECT_NEAR(x[DynamicEkf::kEr], truth.z[kYawRate], 3.29 * std::sqrt(p(4, 4)));
}

TEST(DynamicEkf, SteadyCorneringConvergesToTheSingleTrackClosedForm) {
  // Constant delta and v_x: linear single-track theory (e.g. Rajamani, Vehicle Dynamics and
  // Control, section 3.2) gives r = v delta / (L + K v^2), K = m (l_r / C_f - l_f / C_r) / L
  // with the axle stiffness C, and from the rear axle's balance v_y = l_r r - m l_f v^2 r /
  // (C_r L). The truth drives that circle exactly; the filter sees it through its sensors.
  const auto& c = thesisModel().params().chassis;
  const double v = 8.0, delta = 0.02, L = c.wheelbase();
  const double cf = thesisModel().axleStiffnessFront(), cr = thesisModel().axleStiffnessRear();
  const double k = c.mass_kg * (c.lr_m / cf - c.lf_m / cr) / L;
  ASSERT_NEAR(k, thesisModel().understeerGradient(), 1e-15);
  const double r = v * delta / (L + k * v * v);
  const double vy = c.lr_m * r - c.mass_kg * c.lf_m * v * v * r / (cr * L);
  SensorSpec spec;
  const double sigma_p = 0.5, dt = 1.0 / spec.imu_rate_hz;
  // The truth is the model's own steady state: a tenth of the default model noise.
  DynamicEkfSettings d = dynamicSettings(sigma_p);
  d.lateral_speed_std_mps_sqrt_s = 0.01;
  d.yaw_rate_std_rad_s_sqrt_s = 0.002;
  DynamicEkf ekf(thesisModel(), d);
  SimulatedSensors sensors(spec, sigma_p, 5);
  // The CoG moves on a circle at the speed sqrt(v^2 + v_y^2), turning at r; the heading is the
  // course less the side slip atan(v_y / v).
  const double speed = std::hypot(v, vy), radius = speed / r, beta = std::atan2(vy, v);
  auto truthAt = [&](double t) {
    const double course = r * t;
    State z;
    z << radius * std::sin(course), radius * (1.0 - std::cos(course)), wrapAngle(course - beta), v,
        vy, r;
    return z;
  };
  const OdometrySample o0 = sensors.odometry(truthAt(0.0), 0.0);
  ekf.updateGyro(o0.gyro_rad_s);
  ekf.predict(o0.wheel_speed_mps, delta, 0.0);
  const GnssFix first = sensors.gnss(truthAt(0.0));
  ASSERT_TRUE(ekf.initialise(first.x_m, first.y_m, truthAt(0.0)[kPsi], 0.05));
  const int fixes = 1200;  // 120 s
  for (int kf = 1; kf <= fixes; ++kf) {
    for (int i = 1; i <= 10; ++i) {
      const OdometrySample o = sensors.odometry(truthAt((10 * (kf - 1) + i) * dt), dt);
      ekf.predict(o.wheel_speed_mps, delta, dt);
      ekf.updateGyro(o.gyro_rad_s);
    }
    const GnssFix f = sensors.gnss(truthAt(kf / spec.gnss_rate_hz));
    ekf.updatePosition(f.x_m, f.y_m);
  }
  const auto& x = ekf.mean();
  const auto& p = ekf.covariance();
  // The filter's model keeps cos(delta) and the atan of the slip angles: second-order terms the
  // linear closed form drops, of relative size delta^2 and (v_y + l_f r)^2 / v^2 (< 1e-3 here).
  const double small_angle = 1e-3;
  EXPECT_NEAR(x[DynamicEkf::kEvy], vy, 3.29 * std::sqrt(p(3, 3)) + small_angle * std::abs(vy))
      << "closed form " << vy;
  EXPECT_NEAR(x[DynamicEkf::kEr], r, 3.29 * std::sqrt(p(4, 4)) + small_angle * std::abs(r))
      << "closed form " << r;
  // Not trivially true: the kinematic slip l_r r is far from the dynamic one here.
  EXPECT_GT(std::abs(c.lr_m * r - vy), 10.0 * std::sqrt(p(3, 3)));
  EXPECT_NEAR(wrapAngle(x[DynamicEkf::kEpsi] - truthAt(fixes / spec.gnss_rate_hz)[kPsi]), 0.0,
              3.29 * std::sqrt(p(2, 2)));
}

TEST(DynamicEkf, NonFiniteInputsAreSkippedNotPropagated) {
  DynamicEkfSettings d = dynamicSettings(0.3);
  d.base.gnss_heading_std_rad = 0.02;
  DynamicEkf ekf(thesisModel(), d);
  EXPECT_FALSE(ekf.initialise(kNan, 0.0, 0.0, 0.05));
  EXPECT_FALSE(ekf.initialised());
  ekf.updateGyro(0.01);
  ASSERT_TRUE(ekf.initialise(1.0, 2.0, 0.1, 0.05));
  EXPECT_DOUBLE_EQ(ekf.mean()[DynamicEkf::kEr], 0.01);
  ekf.predict(10.0, 0.01, 0.01);
  const DynamicEkf::Vector x = ekf.mean();
  const DynamicEkf::Matrix p = ekf.covariance();
  EXPECT_EQ(ekf.updatePosition(kNan, 2.0), UpdateOutcome::kSkippedNonFinite);
  EXPECT_EQ(ekf.updateHeading(kNan), UpdateOutcome::kSkippedNonFinite);
  EXPECT_EQ(ekf.updateGyro(std::numeric_limits<double>::infinity()),
            UpdateOutcome::kSkippedNonFinite);
  EXPECT_EQ(ekf.mean(), x);
  EXPECT_EQ(ekf.covariance(), p);
  EXPECT_EQ(ekf.gyroStats().skipped_nonfinite, 1);
  // A non-finite wheel speed or steering angle: the last finite one instead.
  DynamicEkf held = ekf;
  ekf.predict(kNan, kNan, 0.01);
  held.predict(10.0, 0.01, 0.01);
  EXPECT_EQ(ekf.mean(), held.mean());
  EXPECT_EQ(ekf.covariance(), held.covariance());
  EXPECT_EQ(ekf.skippedOdometry(), 3);  // the gyro above, the wheel speed and the steering
  EXPECT_TRUE(ekf.vehicleState().allFinite());
}

// A gyro that disagrees for max_consecutive_rejections updates in a row (a 0.3 rad/s step, far
// beyond the gate) re-initialises the yaw rate from it: r = g - b, with r's covariances those of
// -b. The covariance must stay a covariance (symmetric, positive definite: its Cholesky factor
// exists) through the reset and the updates after it, and the filter must then follow the gyro.
TEST(DynamicEkf, AGyroResetKeepsTheCovariancePositiveDefinite) {
  DynamicEkf ekf(thesisModel(), dynamicSettings(0.3));
  ekf.updateGyro(0.0);
  ASSERT_TRUE(ekf.initialise(0.0, 0.0, 0.0, 0.05));
  auto positiveDefinite = [](const DynamicEkf::Matrix& p) {
    const double asym = (p - p.transpose()).cwiseAbs().maxCoeff();
    return asym <= 1e-12 * p.cwiseAbs().maxCoeff() &&
           Eigen::LLT<DynamicEkf::Matrix>(p).info() == Eigen::Success;
  };
  double x = 0.0;
  for (int k = 0; k < 200; ++k) {  // 2 s straight at 10 m/s, consistent gyro
    ekf.predict(10.0, 0.0, 0.01);
    ekf.updateGyro(0.0);
    x += 0.1;
    if (k % 10 == 9) ekf.updatePosition(x, 0.0);
  }
  ASSERT_TRUE(positiveDefinite(ekf.covariance()));
  const double jump = 0.3;  // rad/s: the gyro now reads a yaw rate the model cannot have
  int resets = 0;
  for (int k = 0; k < 30; ++k) {
    ekf.predict(10.0, 0.0, 0.01);
    if (ekf.updateGyro(jump) == UpdateOutcome::kReset) {
      ++resets;
      EXPECT_NEAR(ekf.mean()[DynamicEkf::kEr], jump - ekf.mean()[DynamicEkf::kEbias], 1e-12);
      EXPECT_TRUE(positiveDefinite(ekf.covariance())) << "right after the reset, k = " << k;
    }
  }
  EXPECT_GE(resets, 1);
  EXPECT_EQ(ekf.gyroStats().resets, resets);
  for (int k = 0; k < 100; ++k) {
    ekf.predict(10.0, 0.0, 0.01);
    ekf.updateGyro(jump);
    ASSERT_TRUE(positiveDefinite(ekf.covariance())) << "after the reset, k = " << k;
  }
  EXPECT_TRUE(ekf.mean().allFinite());
}

TEST(DynamicEkf, AStepAllocatesNothing) {
  if (!kCountingAllocations) GTEST_SKIP() << "allocation counting is off (sanitizer build)";
  DynamicEkfSettings d = dynamicSettings(0.3);
  d.base.gnss_heading_std_rad = 0.02;
  DynamicEkf ekf(thesisModel(), d);
  ekf.updateGyro(0.0);
  ASSERT_TRUE(ekf.initialise(0.0, 0.0, 0.0, 0.05));
  g_allocations = 0;
  g_counting = true;
  for (int k = 0; k < 100; ++k) {
    ekf.predict(10.0, 0.01, 0.01);
    ekf.updateGyro(0.002);
    if (k % 10 == 9) {
      ekf.updatePosition(0.1 * k, 0.0);
      ekf.updateHeading(0.0);
    }
  }
  const State z = ekf.vehicleState();
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_TRUE(z.allFinite());
}

}  // namespace
}  // namespace truckmpc::sim
