// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#include "truckmpc/vehicle/four_wheel_plant.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "truckmpc/vehicle/burckhardt.hpp"

namespace truckmpc::vehicle {

namespace {

void require(bool ok, const char* field, double v, const char* allowed) {
  if (!ok) {
    throw std::invalid_argument(std::string("four-wheel option '") + field + "' = " +
                                std::to_string(v) + " is not allowed; allowed: " + allowed);
  }
}

double clamp(double x, double lo, double hi) noexcept {
  return x < lo ? lo : (x > hi ? hi : x);
}

}  // namespace

void FourWheelOptions::validate() const {
  require(dt_s > 0.0 && dt_s <= 0.01, "dt_s", dt_s, "(0, 0.01]");
  require(slip_speed_eps_mps > 0.0 && slip_speed_eps_mps <= 10.0, "slip_speed_eps_mps",
          slip_speed_eps_mps, "(0, 10]");
  require(rolling_speed_eps_mps > 0.0 && rolling_speed_eps_mps <= 10.0, "rolling_speed_eps_mps",
          rolling_speed_eps_mps, "(0, 10]");
  require(max_steer_rad > 0.0 && max_steer_rad <= 1.5, "max_steer_rad", max_steer_rad, "(0, 1.5]");
}

FourWheelPlant::FourWheelPlant(const VehicleParams& params, const FourWheelOptions& options)
    : params_((params.validate(), params)),
      options_(options),
      powertrain_(params_.powertrain),
      cruise_(params_.cruise),
      dt_(options.dt_s) {
  options_.validate();
  const auto& c = params_.chassis;
  wx_ = {c.lf_m, c.lf_m, -c.lr_m, -c.lr_m};
  wy_ = {0.5 * c.track_front_m, -0.5 * c.track_front_m, 0.5 * c.track_rear_m,
         -0.5 * c.track_rear_m};
  // Static wheel loads, eq. 2.23.
  const double weight = c.mass_kg * kGravity, L = c.wheelbase();
  fz_front_ = weight * c.lr_m / (2.0 * L);
  fz_rear_ = weight * c.lf_m / (2.0 * L);
  const double share = params_.powertrain.brake_share_front;
  // A tyre without a rising linear range (c1 c2 <= c3) slides from zero slip: no relaxation.
  const double slope0 = burckhardtSlopeAtZero(params_.tyre);
  inv_slope0_ = slope0 > 0.0 ? 1.0 / slope0 : 0.0;
  brake_share_ = {0.5 * share, 0.5 * share, 0.5 * (1.0 - share), 0.5 * (1.0 - share)};
  reset(State::Zero());
}

double FourWheelPlant::corneringStiffnessFrontNRad() const {
  return burckhardtSlopeAtZero(params_.tyre) * fz_front_;
}
double FourWheelPlant::corneringStiffnessRearNRad() const {
  return burckhardtSlopeAtZero(params_.tyre) * fz_rear_;
}

void FourWheelPlant::reset(const State& z0) noexcept {
  z_ = z0;
  const double R = params_.wheel.radius_m;
  const double eps = options_.slip_speed_eps_mps;
  for (int i = 0; i < kNumWheels; ++i) {
    omega_[i] = (z_[kVx] - z_[kYawRate] * wy_[i]) / R;
    // Kinematic lateral slip at steering 0 with the wheel rolling (v_R = v_l), as in advance().
    const double vl = z_[kVx] - z_[kYawRate] * wy_[i], vc = z_[kVy] + z_[kYawRate] * wx_[i];
    const double vw = std::sqrt(vl * vl + vc * vc);
    const double cos_a = vw > 1e-12 ? vl / vw : 1.0;
    double den = std::abs(omega_[i] * R * cos_a);
    den = den > vw ? den : vw;
    den = den > eps ? den : eps;
    sig_c_relaxed_[i] = -vc / den;
  }
  const double w_drive = 0.5 * (omega_[kRearLeft] + omega_[kRearRight]);
  gear_ = powertrain_.matchingGear(w_drive);
  // Start the integral at the pedal that holds v_x, so a reset at speed is a steady state.
  const auto& c = params_.chassis;
  const double v = z_[kVx];
  const double resist =
      0.5 * c.drag_coefficient * c.frontal_area_m2 * c.air_density_kg_m3 * v * std::abs(v) +
      c.rolling_resistance_coeff * c.mass_kg * kGravity *
          clamp(v / options_.rolling_speed_eps_mps, -1.0, 1.0);
  cruise_.reset(powertrain_.throttleFor(gear_, w_drive, resist * R));
  time_s_ = 0.0;
  load_ax_mps2_ = 0.0;
  load_ay_mps2_ = 0.0;
  diag_ = FourWheelDiagnostics{};
  diag_.gear = gear_;
}

void FourWheelPlant::step(double v_ref_mps, double delta_rad, double dt_s) noexcept {
  if (!(dt_s > 0.0)) return;
  const Pedals p = cruise_.update(v_ref_mps, z_[kVx], dt_s);
  advance(p.throttle, p.brake, delta_rad, dt_s);
}

void FourWheelPlant::stepPedals(double throttle, double brake, double delta_rad,
                                double dt_s) noexcept {
  if (!(dt_s > 0.0)) return;
  // clamp() passes NaN through; a NaN pedal means no pedal.
  throttle = throttle == throttle ? clamp(throttle, 0.0, 1.0) : 0.0;
  brake = brake == brake ? clamp(brake, 0.0, 1.0) : 0.0;
  advance(throttle, brake, delta_rad, dt_s);
}

void FourWheelPlant::advance(double throttle, double brake, double delta_rad,
                             double dt_s) noexcept {
  const auto& c = params_.chassis;
  const BurckhardtParams& tyre = params_.tyre;
  const double m = c.mass_kg, R = params_.wheel.radius_m, Iw = params_.wheel.inertia_kgm2;
  const double eps = options_.slip_speed_eps_mps;
  const double relax_len = tyre.relaxation_length_m;
  if (delta_rad != delta_rad) delta_rad = 0.0;
  const double delta = clamp(delta_rad, -options_.max_steer_rad, options_.max_steer_rad);
  const double sd = std::sin(delta), cd = std::cos(delta);
  const double psi = z_[kPsi], vx = z_[kVx], vy = z_[kVy], r = z_[kYawRate];

  // Powertrain: one shift decision, then the torque at the rear (driven) axle. The open
  // differential gives each rear wheel half of it; the engine sees the mean rear-wheel speed.
  const double w_drive = 0.5 * (omega_[kRearLeft] + omega_[kRearRight]);
  gear_ = powertrain_.selectGear(gear_, w_drive);
  const PowertrainOutput pt = powertrain_.evaluate(gear_, w_drive, throttle);
  const double brake_total = powertrain_.brakeTorqueNm(brake);

  // Wheel loads: static (eq. 2.23), optionally with quasi-static load transfer.
  std::array<double, kNumWheels> fz = {fz_front_, fz_front_, fz_rear_, fz_rear_};
  if (options_.load_transfer) {
    const double L = c.wheelbase(), h = c.cog_height_m;
    const double dlong = 0.5 * m * load_ax_mps2_ * h / L;  // per wheel, rear gains
    const double share_f = c.lr_m / L;
    const double dlat_f = m * load_ay_mps2_ * h * share_f / c.track_front_m;
    const double dlat_r = m * load_ay_mps2_ * h * (1.0 - share_f) / c.track_rear_m;
    // A left turn (a_y > 0) loads the right (outer) wheels.
    fz[kFrontLeft] += -dlong - dlat_f;
    fz[kFrontRight] += -dlong + dlat_f;
    fz[kRearLeft] += dlong - dlat_r;
    fz[kRearRight] += dlong + dlat_r;
    for (double& f : fz) f = f > 0.0 ? f : 0.0;
  }

  double sum_fx = 0.0, sum_fy = 0.0, moment_z = 0.0;
  for (int i = 0; i < kNumWheels; ++i) {
    const bool front = i < 2;
    const double cw = front ? cd : 1.0, sw = front ? sd : 0.0;
    // Ground-point velocity of the wheel, v + r x p_i, in the body frame, then in the wheel frame.
    const double vix = vx - r * wy_[i], viy = vy + r * wx_[i];
    const double vl = vix * cw + viy * sw, vc = -vix * sw + viy * cw;
    const double vw = std::sqrt(vl * vl + vc * vc);
    const double vr = omega_[i] * R;
    const double cos_a = vw > 1e-12 ? vl / vw : 1.0, sin_a = vw > 1e-12 ? -vc / vw : 0.0;
    // Kiencke-Nielsen denominator max(v_w, v_R cos(alpha)) of eq. 2.24, held above eps.
    double den = std::abs(vr * cos_a);
    den = den > vw ? den : vw;
    den = den > eps ? den : eps;
    const double inv_den = 1.0 / den;
    // Slip vector in the wheel frame (see combinedSlipForce): (v_R - v_l, -v_c) / den.
    const double sig_l = (vr - vl) * inv_den, sig_c_kin = -vc * inv_den;
    // Lateral relaxation (Pacejka ch. 7): d(sig_c)/dt = (|v_w| / sigma) (sig_c_kin - sig_c),
    // solved exactly over the step with sig_c_kin held, so stable for every speed and dt. |v_w|
    // is floored at eps (as the slip denominator), so at rest the lag is sigma / eps, not frozen.
    // The length shrinks with the local slope of mu at the kinematic slip (Pacejka ch. 7, the
    // non-linear model: sigma = C_F,alpha(slip) / C_carcass), so a sliding tyre (beyond the
    // friction peak) has no memory and its force always opposes the sliding velocity.
    double sig_c = sig_c_kin;
    if (relax_len > 0.0) {
      const double s_kin = std::sqrt(sig_l * sig_l + sig_c_kin * sig_c_kin);
      const double slope = burckhardtEvaluate(tyre, s_kin).dmu_ds * inv_slope0_;
      const double len = slope > 0.0 ? relax_len * slope : 0.0;
      const double v_relax = vw > eps ? vw : eps;
      const double decay = len > 0.0 ? std::exp(-v_relax * dt_s / len) : 0.0;
      sig_c = sig_c_kin + decay * (sig_c_relaxed_[i] - sig_c_kin);
    }
    sig_c_relaxed_[i] = sig_c;
    const double s = std::sqrt(sig_l * sig_l + sig_c * sig_c);
    const BurckhardtEval be = burckhardtEvaluate(tyre, s);
    const double fl = be.mu_over_s * sig_l * fz[i], fc = be.mu_over_s * sig_c * fz[i];
    // To the body frame (eq. 2.21) and into the sums (eq. 2.20d-f with lever arms +-b/2).
    const double fxi = fl * cw - fc * sw, fyi = fl * sw + fc * cw;
    sum_fx += fxi;
    sum_fy += fyi;
    moment_z += wx_[i] * fyi - wy_[i] * fxi;

    // Wheel spin (eq. 2.25), linearly implicit in the tyre force so the stiff slip dynamics
    // (time constant well below 1 ms near standstill) stay stable at dt = 1 ms; the brake is a
    // Coulomb torque solved exactly (the wheel sticks at 0 when the brake can hold it).
    const double c2 = s > 1e-12 ? (sig_l / s) * (sig_l / s) : 0.0;
    double dfl_domega = fz[i] * (be.mu_over_s * (1.0 - c2) + be.dmu_ds * c2) * R * inv_den;
    dfl_domega = dfl_domega > 0.0 ? dfl_domega : 0.0;
    const double drive = front ? 0.0 : 0.5 * pt.axle_torque_nm;
    const double ddrive = front ? 0.0 : 0.25 * pt.daxle_torque_dwheel_speed;
    const double mass_eff = Iw / dt_s + R * dfl_domega + (ddrive < 0.0 ? -ddrive : 0.0);
    const double w_free = omega_[i] + (drive - R * fl) / mass_eff;
    const double tb = brake_total * brake_share_[i];
    const double hold = tb / mass_eff;
    double w_next;
    if (std::abs(w_free) <= hold) {
      w_next = 0.0;
    } else {
      w_next = w_free > 0.0 ? w_free - hold : w_free + hold;
    }

    WheelDiagnostics& d = diag_.wheels[i];
    d.speed_rad_s = omega_[i];
    d.ground_speed_mps = vw;
    d.slip_angle_rad = std::atan2(sin_a, cos_a);
    d.long_slip = (vr * cos_a - vw) * inv_den;
    d.lat_slip = vr * sin_a * inv_den;
    d.lat_slip_kinematic = sig_c_kin;
    d.lat_slip_relaxed = sig_c;
    d.resultant_slip = s;
    d.mu = be.mu;
    d.normal_force_n = fz[i];
    d.longitudinal_force_n = fl;
    d.lateral_force_n = fc;
    d.drive_torque_nm = drive;
    d.brake_torque_nm = tb;
    omega_[i] = w_next;
  }

  // Resistances on the chassis, opposing v_x (eq. 2.10, 2.12).
  const double air =
      0.5 * c.drag_coefficient * c.frontal_area_m2 * c.air_density_kg_m3 * vx * std::abs(vx);
  const double roll = c.rolling_resistance_coeff * m * kGravity *
                      clamp(vx / options_.rolling_speed_eps_mps, -1.0, 1.0);

  // Chassis (eq. 2.20), forward Euler.
  const double vx_dot = (sum_fx - air - roll) / m + vy * r;
  const double vy_dot = sum_fy / m - vx * r;
  const double r_dot = moment_z / c.yaw_inertia_kgm2;
  const double psi_dot =
      options_.heading == HeadingMode::kKinematic ? vx * (sd / cd) / c.wheelbase() : r;
  const double sp = std::sin(psi), cp = std::cos(psi);
  z_[kX] += dt_s * (vx * cp - vy * sp);
  z_[kY] += dt_s * (vx * sp + vy * cp);
  z_[kPsi] += dt_s * psi_dot;
  z_[kVx] += dt_s * vx_dot;
  z_[kVy] += dt_s * vy_dot;
  z_[kYawRate] += dt_s * r_dot;
  time_s_ += dt_s;
  load_ax_mps2_ = sum_fx / m;
  load_ay_mps2_ = sum_fy / m;

  diag_.gear = gear_;
  diag_.engine_rpm = pt.engine_rpm;
  diag_.engine_torque_nm = pt.engine_torque_nm;
  diag_.clutch_slipping = pt.clutch_slipping;
  diag_.throttle = throttle;
  diag_.brake = brake;
  diag_.axle_torque_nm = pt.axle_torque_nm;
  diag_.brake_torque_nm = brake_total;
  diag_.air_drag_n = air;
  diag_.rolling_resistance_n = roll;
  diag_.vx_dot_mps2 = vx_dot;
  diag_.vy_dot_mps2 = vy_dot;
  diag_.yaw_accel_rad_s2 = r_dot;
  diag_.heading_rate_rad_s = psi_dot;
  diag_.longitudinal_accel_mps2 = vx_dot - vy * psi_dot;
  diag_.lateral_accel_mps2 = vy_dot + vx * psi_dot;
}

}  // namespace truckmpc::vehicle
