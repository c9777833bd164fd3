// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#include "sim/detail/plants.hpp"

#include <algorithm>
#include <cmath>

#include "truckmpc/vehicle/four_wheel_plant.hpp"

namespace truckmpc::sim::detail {

namespace {

class BicyclePlant final : public Plant {
 public:
  BicyclePlant(const vehicle::VehicleParams& p, const RunSpec& s)
      : model_(p, makeOptions(s)), dt_(s.bicycle_dt_s) {}
  void reset(const State& z0) override {
    z_ = z0;
    last_u_.setZero();
  }
  void advance(const Input& u, double dt, double& max_lat, double& max_long,
               const PlantStepObserver& observer) noexcept override {
    const int n = std::max(1, static_cast<int>(std::lround(dt / dt_)));
    const double h = dt / n;
    last_u_ = u;
    for (int i = 0; i < n; ++i) {
      z_ = model_.step(z_, u, h);
      holdWhenBraking(u);
      max_lat = std::max(max_lat, std::abs(lateralAccel()));
      max_long = std::max(max_long, std::abs(longAccel()));
      if (observer && observer((i + 1) * h)) return;
    }
  }
  const State& state() const noexcept override { return z_; }
  double lateralAccel() const noexcept override {
    const State f = model_.derivative(z_, last_u_);
    return f[kVy] + z_[kVx] * f[kPsi];
  }
  double longAccel() const noexcept override {
    const State f = model_.derivative(z_, last_u_);
    return f[kVx] - z_[kVy] * f[kPsi];
  }

 private:
  // A brake is a friction force against the motion: it stops the truck and holds it at rest,
  // it never drives it backwards. The bicycle model's a is a signed force, so a braking command
  // that would take v_x below zero ends at rest instead (with the brake holding the chassis).
  void holdWhenBraking(const Input& u) noexcept {
    if (u[kAccel] <= 0.0 && z_[kVx] <= 0.0) {
      z_[kVx] = 0.0;
      z_[kVy] = 0.0;
      z_[kYawRate] = 0.0;
    }
  }
  static vehicle::BicycleOptions makeOptions(const RunSpec& s) {
    vehicle::BicycleOptions o = s.controller.model;
    o.heading = s.plant_heading;
    o.integrator = s.bicycle_integrator;
    return o;
  }
  vehicle::BicycleModel model_;
  double dt_;
  State z_ = State::Zero();
  Input last_u_ = Input::Zero();
};

class FourWheel final : public Plant {
 public:
  FourWheel(const vehicle::VehicleParams& p, const RunSpec& s)
      : plant_(p, makeOptions(s)),
        cruise_(p.cruise),
        lookahead_(s.cruise_lookahead_s),
        interface_(s.longitudinal) {}
  void reset(const State& z0) override {
    plant_.reset(z0);
    cruise_.reset(0.0);
    max_ltr_ = max_roll_ = 0.0;
    lift_steps_ = 0;
  }
  void advance(const Input& u, double dt, double& max_lat, double& max_long,
               const PlantStepObserver& observer) noexcept override {
    const double v0 = plant_.state()[kVx];
    // Thesis section 5.1: the acceleration command becomes a velocity reference T_R ahead.
    const double v_ref = v0 + u[kAccel] * lookahead_;
    const double h = plant_.options().dt_s;
    const int n = std::max(1, static_cast<int>(std::lround(dt / h)));
    for (int i = 0; i < n; ++i) {
      if (interface_ == LongitudinalInterface::kCruiseLookahead) {
        plant_.step(v_ref, u[kSteer]);
      } else {
        stepFeedforward(u[kAccel], u[kSteer], v0 + u[kAccel] * (i + 1) * h, h);
      }
      const auto& d = plant_.diagnostics();
      max_lat = std::max(max_lat, std::abs(d.lateral_accel_mps2));
      max_long = std::max(max_long, std::abs(d.longitudinal_accel_mps2));
      max_ltr_ = std::max(
          {max_ltr_, std::abs(d.load_transfer_ratio[0]), std::abs(d.load_transfer_ratio[1])});
      max_roll_ = std::max(max_roll_, std::abs(d.roll_rad));
      if (d.wheel_lift) ++lift_steps_;
      if (observer && observer((i + 1) * h)) return;
    }
  }
  void rollExtremes(RunMetrics& m) const noexcept override {
    m.max_load_transfer_ratio = max_ltr_;
    m.wheel_lift_steps = lift_steps_;
    m.max_roll_rad = max_roll_;
  }
  const State& state() const noexcept override { return plant_.state(); }
  double lateralAccel() const noexcept override { return plant_.diagnostics().lateral_accel_mps2; }
  double longAccel() const noexcept override {
    return plant_.diagnostics().longitudinal_accel_mps2;
  }
  int gear() const noexcept override { return plant_.gear(); }

 private:
  static vehicle::FourWheelOptions makeOptions(const RunSpec& s) {
    vehicle::FourWheelOptions o;
    o.heading = s.plant_heading;
    // The scenario's actuator rate, when given, replaces the vehicle file's.
    o.steering_rate_override_rad_s = s.steering_actuator_rate_rad_s;
    return o;
  }
  // Pedals for the force m a + F_r + F_a through the powertrain's maps, plus PI on the planned
  // speed; throttle and brake are never both applied.
  void stepFeedforward(double a, double steer, double v_plan, double h) noexcept {
    const auto& p = plant_.params();
    const auto& c = p.chassis;
    const State& z = plant_.state();
    const double vx = z[kVx];
    const double resist = plant_.resistanceN(vx);
    // Wheel inertia: four wheels spun up with the chassis.
    const double mass =
        c.mass_kg + 4.0 * p.wheel.inertia_kgm2 / (p.wheel.radius_m * p.wheel.radius_m);
    const double torque_ff = (mass * a + resist) * p.wheel.radius_m;
    const vehicle::Pedals fb = cruise_.update(v_plan, vx, h);
    const double fb_pedal = fb.throttle - fb.brake;
    const auto& w = plant_.wheelSpeeds();
    const double w_drive = 0.5 * (w[vehicle::kRearLeft] + w[vehicle::kRearRight]);
    double throttle = 0.0, brake = 0.0;
    if (torque_ff >= 0.0) {
      throttle = plant_.powertrain().throttleFor(plant_.gear(), w_drive, torque_ff);
    } else {
      brake = -torque_ff / p.powertrain.max_brake_torque_nm;
    }
    double pedal = throttle - brake + fb_pedal;
    pedal = std::clamp(pedal, -1.0, 1.0);
    plant_.stepPedals(pedal > 0.0 ? pedal : 0.0, pedal < 0.0 ? -pedal : 0.0, steer, h);
  }

  vehicle::FourWheelPlant plant_;
  vehicle::CruiseController cruise_;
  double lookahead_;
  LongitudinalInterface interface_;
  double max_ltr_ = 0.0, max_roll_ = 0.0;
  int lift_steps_ = 0;
};

}  // namespace

std::unique_ptr<Plant> makePlant(const vehicle::VehicleParams& params, const RunSpec& spec) {
  if (spec.plant == PlantKind::kBicycle) return std::make_unique<BicyclePlant>(params, spec);
  return std::make_unique<FourWheel>(params, spec);
}

}  // namespace truckmpc::sim::detail
