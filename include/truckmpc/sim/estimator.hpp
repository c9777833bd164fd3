// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#pragma once

/// @file
/// State estimation between the sensors and the controller (docs/estimator.md): the simulated
/// sensors of a run (GNSS position and optional heading at their own rate, wheel-speed odometry
/// with a scale error, a yaw-rate gyro with a drifting bias, all drawn from the plant's true
/// state with seeded noise) and an extended Kalman filter that fuses them on a kinematic
/// odometry model. The EKF's maths: Thrun, Burgard & Fox, Probabilistic Robotics (2005),
/// table 3.3; the Joseph-form update and the innovation tests: Bar-Shalom, Li & Kirubarajan,
/// Estimation with Applications to Tracking and Navigation (2001), sections 5.2 and 5.4.

#include <cmath>
#include <cstdint>
#include <random>

#include <Eigen/Core>

#include "truckmpc/common/types.hpp"
#include "truckmpc/vehicle/bicycle_model.hpp"
#include "truckmpc/vehicle/vehicle_params.hpp"

namespace truckmpc::sim {

/// The sensors of a run (the truth they measure is the plant's state). Defaults: an automotive
/// yaw-rate sensor and ABS wheel speeds, a consumer GNSS receiver at 10 Hz (its position noise
/// is RunSpec::position_noise_std_m).
struct SensorSpec {
  double gnss_rate_hz = 10.0;         ///< GNSS fixes per second [1/s]
  double gnss_heading_std_rad = 0.0;  ///< GNSS (dual-antenna) heading noise; 0 = no heading [rad]
  double imu_rate_hz = 100.0;         ///< wheel-speed and gyro samples per second [1/s]
  double wheel_speed_std_mps = 0.05;  ///< white noise of one wheel-speed sample [m/s]
  /// The wheel speed reads (1 + this) v_x (a tyre radius off by this fraction) [-].
  double wheel_speed_scale_error = 0.01;
  double gyro_std_rad_s = 0.002;   ///< white noise of one gyro sample [rad/s]
  double gyro_bias_rad_s = 0.005;  ///< the gyro's bias at t = 0 (it then drifts) [rad/s]
  /// Random walk of the gyro bias: its standard deviation grows by this times sqrt(t)
  /// [rad/s/s^0.5].
  double gyro_bias_walk_rad_s_sqrt_s = 1e-5;
  /// Without a GNSS heading the EKF starts from the map's direction at the first fix, trusted
  /// this much (map matching; the truck stands in its lane) [rad].
  double map_heading_std_rad = 0.05;
  /// The EKF's white position noise for what its kinematic model leaves out (side slip beyond
  /// v_y = l_r r, wheel slip); a filter setting, kept beside the sensors it fuses [m/s^0.5].
  double model_position_std_m_sqrt_s = 0.02;
  /// The dynamic EKF's white noise on the lateral-speed and yaw-rate derivatives for what its
  /// single-track model leaves out of the four-wheel truck (tyre relaxation, load transfer, the
  /// tyre curve beyond its slope, the steering actuator); filter settings [m/s/s^0.5],
  /// [rad/s/s^0.5] (docs/estimator.md, "The dynamic EKF").
  double model_lateral_speed_std_mps_sqrt_s = 0.3;
  double model_yaw_rate_std_rad_s_sqrt_s = 0.1;

  /// Throws std::invalid_argument naming the field (prefix "sensors.") when a value is not allowed.
  void validate() const;
};

/// One sample of the odometry sensors.
struct OdometrySample {
  double wheel_speed_mps = 0.0;  ///< (1 + scale error) v_x + noise [m/s]
  double gyro_rad_s = 0.0;       ///< yaw rate + bias + noise [rad/s]
};

/// One GNSS fix.
struct GnssFix {
  double x_m = 0.0, y_m = 0.0;  ///< position of the CoG + noise [m]
  double heading_rad = NAN;     ///< heading + noise, NaN when the receiver has none [rad]
};

/// The simulated sensors: every draw comes from one seeded generator, in a fixed order, so a run
/// is reproducible. The gyro bias drifts by its random walk at every odometry sample.
class SimulatedSensors {
 public:
  SimulatedSensors(const SensorSpec& spec, double position_std_m, std::uint64_t seed) noexcept;
  /// Odometry at the end of an interval of dt_s (the bias walks over it) from the true state.
  OdometrySample odometry(const State& truth, double dt_s) noexcept;
  /// A GNSS fix of the true state.
  GnssFix gnss(const State& truth) noexcept;
  double gyroBias() const noexcept { return bias_; }  ///< the true bias now [rad/s]

 private:
  SensorSpec spec_;
  double position_std_m_;
  double bias_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

/// The noise model the EKF assumes (docs/estimator.md). Each standard deviation describes one
/// sensor as its data sheet would; the filter is told these, never the simulated truth.
struct EkfSettings {
  double gnss_position_std_m = 0.1;           ///< per axis [m]
  double gnss_heading_std_rad = 0.0;          ///< 0 = the receiver gives no heading [rad]
  double wheel_speed_std_mps = 0.05;          ///< per sample [m/s]
  double gyro_std_rad_s = 0.002;              ///< per sample [rad/s]
  double gyro_bias_walk_rad_s_sqrt_s = 1e-5;  ///< [rad/s/s^0.5]
  double gyro_bias_prior_std_rad_s = 0.01;    ///< the bias bound of the data sheet [rad/s]
  /// The wheel-speed gain c (v_x = c * wheel speed) starts at 1 with this standard deviation and
  /// walks by wheel_gain_walk_sqrt_s per sqrt(s) (tyre wear, load, pressure) [-].
  double wheel_gain_prior_std = 0.02;
  double wheel_gain_walk_sqrt_s = 1e-4;  ///< [1/s^0.5]
  /// White process noise on X and Y for what the kinematic model leaves out (tyre side slip
  /// beyond v_y = l_r r, wheel slip) [m/s^0.5].
  double model_position_std_m_sqrt_s = 0.02;
  double lr_m = 0.0;  ///< CoG to rear axle: v_y = l_r r (no side slip at the rear axle) [m]
  /// An update whose normalised innovation squared exceeds the chi-square quantile of this
  /// probability is rejected as an outlier [-].
  double gate_probability = 0.999;
  /// After this many rejections in a row the filter trusts the sensor again: it re-initialises
  /// the position from the fix (a jump in the truth, or a filter that has lost it) [-].
  int max_consecutive_rejections = 10;

  /// Throws std::invalid_argument naming the field when a value is not allowed.
  void validate() const;
};

/// Innovation statistics of one sensor (Bar-Shalom et al. section 5.4: for a consistent filter
/// the normalised innovation squared is chi-square with `dim` degrees of freedom, mean dim).
struct InnovationStats {
  int dim = 0;                ///< measurement dimension [-]
  int accepted = 0;           ///< updates applied [-]
  int rejected = 0;           ///< updates rejected by the gate [-]
  int skipped_nonfinite = 0;  ///< measurements with a non-finite value, skipped [-]
  int resets = 0;             ///< re-initialisations after max_consecutive_rejections [-]
  double nis_sum = 0.0;       ///< sum of the NIS of the accepted updates [-]
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();     ///< of the innovations (accepted)
  Eigen::Vector2d sum_sq = Eigen::Vector2d::Zero();  ///< of their squares
  double nisMean() const noexcept;                   ///< NaN without updates [-]
  double mean(int i) const noexcept;                 ///< innovation mean of component i
  double stddev(int i) const noexcept;               ///< innovation standard deviation of i
};

/// The outcome of one measurement update.
enum class UpdateOutcome { kAccepted, kRejected, kSkippedNonFinite, kReset, kInitialised };
const char* toString(UpdateOutcome o) noexcept;

/// Extended Kalman filter on a kinematic odometry model. State x = [X, Y, psi, b, c]: the CoG
/// position [m], heading [rad], gyro bias b [rad/s] and wheel-speed gain c [-]. Process, per
/// odometry sample (wheel speed w, gyro g, interval dt; Thrun et al. table 3.3 with the
/// odometry as the input):
///   r = g - b,  v = c w,  v_y = l_r r,  psi_m = psi + r dt / 2,
///   X+ = X + dt (v cos psi_m - v_y sin psi_m),  Y+ = Y + dt (v sin psi_m + v_y cos psi_m),
///   psi+ = psi + r dt,  b+ = b + walk,  c+ = c + walk;
/// the sample noise enters through the input Jacobian. Measurements: z = [X, Y] (+ noise), and
/// optionally z = psi. Covariance update in Joseph form; every step allocates nothing and never
/// throws; a non-finite sample or fix is skipped (counted), never propagated.
class Ekf {
 public:
  static constexpr int kN = 5;
  enum Index : int { kEx = 0, kEy = 1, kEpsi = 2, kEbias = 3, kEgain = 4 };
  using Vector = Eigen::Matrix<double, kN, 1>;
  using Matrix = Eigen::Matrix<double, kN, kN>;

  explicit Ekf(const EkfSettings& settings);  ///< validates the settings

  /// Starts the filter from the first measurements: the position of the first fix (covariance
  /// gnss_position_std_m^2), a heading with its standard deviation (a GNSS heading, or a prior
  /// such as the map's direction at the start), the bias at 0 and the gain at 1 with their
  /// priors. Ignored (returns false) when a value is non-finite.
  bool initialise(double x_m, double y_m, double heading_rad, double heading_std_rad) noexcept;
  bool initialised() const noexcept { return initialised_; }

  /// Propagates over dt_s with the odometry sampled at its end. A non-finite value is replaced by
  /// its last finite one (counted in skippedOdometry()). Before initialise() it only remembers
  /// the sample.
  void predict(const OdometrySample& odo, double dt_s) noexcept;
  /// Position update with a fix's X, Y.
  UpdateOutcome updatePosition(double x_m, double y_m) noexcept;
  /// Heading update (needs gnss_heading_std_rad > 0); the innovation is wrapped to (-pi, pi].
  UpdateOutcome updateHeading(double heading_rad) noexcept;

  /// The state the controller sees: X, Y, psi from the filter, v_x = c w, r = g - b and
  /// v_y = l_r r from the last odometry sample.
  State vehicleState() const noexcept;
  const Vector& mean() const noexcept { return x_; }
  const Matrix& covariance() const noexcept { return p_; }
  const InnovationStats& positionStats() const noexcept { return pos_stats_; }
  const InnovationStats& headingStats() const noexcept { return head_stats_; }
  int skippedOdometry() const noexcept { return skipped_odometry_; }
  /// The NIS of the last accepted or rejected update [-].
  double lastNis() const noexcept { return last_nis_; }

 private:
  EkfSettings s_;
  double gate2_, gate1_;  // chi-square gates of 2 and 1 degrees of freedom
  bool initialised_ = false;
  Vector x_ = Vector::Zero();
  Matrix p_ = Matrix::Zero();
  OdometrySample last_{0.0, 0.0};
  int skipped_odometry_ = 0;
  int pos_rejections_ = 0, head_rejections_ = 0;
  double last_nis_ = NAN;
  InnovationStats pos_stats_, head_stats_;
};

/// The noise model of the dynamic EKF: the kinematic EKF's sensors and gate, plus the
/// single-track model's process noise and the prior of the lateral speed.
struct DynamicEkfSettings {
  /// Sensors, priors of the bias and the wheel gain, the gate; lr_m is not used (the lateral
  /// speed is a state).
  EkfSettings base;
  /// White noise on dv_y/dt for the single-track model's mismatch [m/s/s^0.5].
  double lateral_speed_std_mps_sqrt_s = 0.3;
  /// White noise on dr/dt for the single-track model's mismatch [rad/s/s^0.5].
  double yaw_rate_std_rad_s_sqrt_s = 0.1;
  /// The lateral speed starts at the kinematic l_r r with this standard deviation [m/s].
  double lateral_speed_prior_std_mps = 0.2;
  /// The lateral dynamics are integrated by Euler sub-steps short enough that dt times the
  /// largest row sum of their Jacobian stays below this (stiff tyres at low speed) [-].
  double max_step_stiffness = 0.25;

  /// Throws std::invalid_argument naming the field when a value is not allowed.
  void validate() const;
};

/// Extended Kalman filter on a dynamic single-track (bicycle) process model: the lateral speed
/// and the yaw rate are states driven by the applied steering command, the gyro is a
/// measurement. State x = [X, Y, psi, v_y, r, b, c]: the CoG position [m], heading [rad],
/// lateral speed [m/s] and yaw rate [rad/s] in the body frame, gyro bias [rad/s], wheel-speed
/// gain [-]. Inputs: the wheel speed w (v_x = c w) and the steering angle delta, held over a
/// sample interval. Continuous model (vehicle::BicycleModel, the controller's prediction model,
/// thesis eq. 2.13 with the prediction's cornering stiffness):
///   dX/dt = v_x cos psi - v_y sin psi,  dY/dt = v_x sin psi + v_y cos psi,  dpsi/dt = r,
///   dv_y/dt = f_vy(v_x, v_y, r, delta) + w_vy,  dr/dt = f_r(v_x, v_y, r, delta) + w_r,
///   db/dt = w_b,  dc/dt = w_c;
/// integrated by Euler sub-steps (max_step_stiffness), the covariance with the product of the
/// sub-steps' Jacobians. Measurements: the gyro z = r + b at the odometry rate, the GNSS
/// position z = [X, Y] and optionally z = psi. Joseph-form updates with a chi-square gate, as
/// Ekf; every call allocates nothing and never throws.
class DynamicEkf {
 public:
  static constexpr int kN = 7;
  enum Index : int { kEx = 0, kEy = 1, kEpsi = 2, kEvy = 3, kEr = 4, kEbias = 5, kEgain = 6 };
  using Vector = Eigen::Matrix<double, kN, 1>;
  using Matrix = Eigen::Matrix<double, kN, kN>;

  /// model: the controller's prediction model (its parameters and options); validates settings.
  DynamicEkf(const vehicle::BicycleModel& model, const DynamicEkfSettings& settings);

  /// Starts the filter as Ekf::initialise; the yaw rate from the last gyro sample with the bias
  /// at 0 (r = g - b: variance gyro^2 + bias prior^2, correlated with b), v_y = l_r r with
  /// lateral_speed_prior_std_mps. Ignored (returns false) when a value is non-finite.
  bool initialise(double x_m, double y_m, double heading_rad, double heading_std_rad) noexcept;
  bool initialised() const noexcept { return initialised_; }

  /// Propagates over dt_s with the wheel speed sampled at its end and the steering applied
  /// over it [rad]. A non-finite wheel speed or steering angle is replaced by its last finite
  /// value (counted in skippedOdometry()). Before initialise() it only remembers the inputs.
  void predict(double wheel_speed_mps, double steer_rad, double dt_s) noexcept;
  /// Gyro update z = r + b; before initialise() it only remembers the sample.
  UpdateOutcome updateGyro(double gyro_rad_s) noexcept;
  /// Position update with a fix's X, Y.
  UpdateOutcome updatePosition(double x_m, double y_m) noexcept;
  /// Heading update (needs gnss_heading_std_rad > 0); the innovation is wrapped to (-pi, pi].
  UpdateOutcome updateHeading(double heading_rad) noexcept;

  /// The mean after dt_s from x with the inputs held, and the Jacobians of that map: f with
  /// respect to the state, l with respect to the wheel speed (the process maths, for the tests).
  Vector transition(const Vector& x, double wheel_speed_mps, double steer_rad, double dt_s,
                    Matrix& f, Vector& l) const noexcept;

  /// The state the controller sees: X, Y, psi, v_y, r from the filter, v_x = c w (last sample).
  State vehicleState() const noexcept;
  const Vector& mean() const noexcept { return x_; }
  const Matrix& covariance() const noexcept { return p_; }
  const InnovationStats& positionStats() const noexcept { return pos_stats_; }
  const InnovationStats& headingStats() const noexcept { return head_stats_; }
  const InnovationStats& gyroStats() const noexcept { return gyro_stats_; }
  int skippedOdometry() const noexcept { return skipped_odometry_; }
  double lastNis() const noexcept { return last_nis_; }  ///< of the last update [-]

 private:
  // The continuous model at x: derivative, Jacobian with respect to x and to the wheel speed.
  void continuous(const Vector& x, double w, double steer, Vector& xdot, Matrix& a,
                  Vector& dw) const noexcept;
  int subSteps(const Vector& x, double w, double steer, double dt) const noexcept;
  // transition() with the discretised process noise q of the sub-steps.
  Vector propagate(const Vector& x, double w, double steer, double dt, Matrix& f, Vector& l,
                   Matrix& q) const noexcept;

  vehicle::BicycleModel model_;
  DynamicEkfSettings s_;
  double gate2_, gate1_;
  bool initialised_ = false;
  Vector x_ = Vector::Zero();
  Matrix p_ = Matrix::Zero();
  double last_w_ = 0.0, last_steer_ = 0.0, last_g_ = 0.0;
  int skipped_odometry_ = 0;
  int pos_rejections_ = 0, head_rejections_ = 0, gyro_rejections_ = 0;
  double last_nis_ = NAN;
  InnovationStats pos_stats_, head_stats_, gyro_stats_;
};

}  // namespace truckmpc::sim
