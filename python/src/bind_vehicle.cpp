// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// truckmpc.Vehicle, load_vehicle, BicycleModel, FourWheelModel, FourWheelState.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <string>

#include "bindings.hpp"
#include "truckmpc/vehicle/bicycle_model.hpp"
#include "truckmpc/vehicle/four_wheel_plant.hpp"
#include "truckmpc/vehicle/vehicle_file.hpp"

namespace truckmpc::python {

namespace {

using vehicle::VehicleParams;

vehicle::HeadingMode headingFrom(const std::string& s) {
  if (s == "yaw_rate_state") return vehicle::HeadingMode::kYawRateState;
  if (s == "kinematic") return vehicle::HeadingMode::kKinematic;
  raiseError("heading: '" + s + "' is not allowed; allowed: yaw_rate_state, kinematic");
}

vehicle::Integrator integratorFrom(const std::string& s) {
  if (s == "euler") return vehicle::Integrator::kEuler;
  if (s == "rk4") return vehicle::Integrator::kRk4;
  raiseError("integrator: '" + s + "' is not allowed; allowed: euler, rk4");
}

vehicle::LoadTransferMode loadTransferFrom(const std::string& s) {
  if (s == "vehicle") return vehicle::LoadTransferMode::kVehicle;
  if (s == "off") return vehicle::LoadTransferMode::kOff;
  if (s == "on") return vehicle::LoadTransferMode::kOn;
  raiseError("load_transfer: '" + s + "' is not allowed; allowed: vehicle, off, on");
}

py::dict diagnosticsDict(const vehicle::FourWheelDiagnostics& d) {
  py::dict o;
  o["gear"] = d.gear;
  o["engine_rpm"] = d.engine_rpm;
  o["engine_torque_nm"] = d.engine_torque_nm;
  o["clutch_slipping"] = d.clutch_slipping;
  o["throttle"] = d.throttle;
  o["brake"] = d.brake;
  o["axle_torque_nm"] = d.axle_torque_nm;
  o["brake_torque_nm"] = d.brake_torque_nm;
  o["air_drag_n"] = d.air_drag_n;
  o["rolling_resistance_n"] = d.rolling_resistance_n;
  o["vx_dot_mps2"] = d.vx_dot_mps2;
  o["vy_dot_mps2"] = d.vy_dot_mps2;
  o["yaw_accel_rad_s2"] = d.yaw_accel_rad_s2;
  o["heading_rate_rad_s"] = d.heading_rate_rad_s;
  o["longitudinal_accel_mps2"] = d.longitudinal_accel_mps2;
  o["lateral_accel_mps2"] = d.lateral_accel_mps2;
  o["steer_rad"] = d.steer_rad;
  o["roll_rad"] = d.roll_rad;
  o["load_transfer_ratio"] = d.load_transfer_ratio;
  o["wheel_lift"] = d.wheel_lift;
  o["standstill_hold"] = d.standstill_hold;
  py::list wheels;
  for (const auto& w : d.wheels) {
    py::dict wd;
    wd["speed_rad_s"] = w.speed_rad_s;
    wd["slip_angle_rad"] = w.slip_angle_rad;
    wd["long_slip"] = w.long_slip;
    wd["lat_slip"] = w.lat_slip;
    wd["mu"] = w.mu;
    wd["normal_force_n"] = w.normal_force_n;
    wd["longitudinal_force_n"] = w.longitudinal_force_n;
    wd["lateral_force_n"] = w.lateral_force_n;
    wheels.append(wd);
  }
  o["wheels"] = wheels;
  return o;
}

void bindBicycle(py::module_& m) {
  py::class_<vehicle::BicycleModel>(
      m, "BicycleModel",
      "The dynamic bicycle model (thesis eq. 2.13 / 5.2): z = [X, Y, psi, v_x, v_y, yaw_rate], "
      "u = [a, delta].")
      .def(py::init([](const VehicleParams& p, const std::string& heading,
                       const std::string& integrator, double blend_low_mps, double blend_high_mps,
                       double kinematic_tau_s) {
             vehicle::BicycleOptions o;
             o.heading = headingFrom(heading);
             o.integrator = integratorFrom(integrator);
             o.blend_low_mps = blend_low_mps;
             o.blend_high_mps = blend_high_mps;
             o.kinematic_tau_s = kinematic_tau_s;
             o.validate();
             return vehicle::BicycleModel(p, o);
           }),
           py::arg("vehicle"), py::arg("heading") = "yaw_rate_state",
           py::arg("integrator") = "euler", py::arg("blend_low_mps") = 1.0,
           py::arg("blend_high_mps") = 3.0, py::arg("kinematic_tau_s") = 0.1)
      .def("f", &vehicle::BicycleModel::derivative, py::arg("z"), py::arg("u"),
           "Continuous dynamics z_dot = f(z, u).")
      .def(
          "jacobians",
          [](const vehicle::BicycleModel& b, const State& z, const Input& u) {
            StateMatrix A;
            InputMatrix B;
            b.jacobians(z, u, A, B);
            return py::make_tuple(A, B);
          },
          py::arg("z"), py::arg("u"), "Analytic (A, B) = (df/dz, df/du) at (z, u).")
      .def("step", &vehicle::BicycleModel::step, py::arg("z"), py::arg("u"), py::arg("dt_s"),
           "One discrete step F(z, u) over dt_s with the model's integrator.")
      .def(
          "step_with_jacobians",
          [](const vehicle::BicycleModel& b, const State& z, const Input& u, double dt) {
            StateMatrix Ad;
            InputMatrix Bd;
            const State next = b.stepWithJacobians(z, u, dt, Ad, Bd);
            return py::make_tuple(next, Ad, Bd);
          },
          py::arg("z"), py::arg("u"), py::arg("dt_s"),
          "(F(z, u), dF/dz, dF/du) of one discrete step (exact for the integrator).")
      .def(
          "forces",
          [](const vehicle::BicycleModel& b, const State& z, const Input& u) {
            const auto f = b.forces(z, u);
            py::dict d;
            d["alpha_front_rad"] = f.alpha_front_rad;
            d["alpha_rear_rad"] = f.alpha_rear_rad;
            d["lateral_front_n"] = f.lateral_front_n;
            d["lateral_rear_n"] = f.lateral_rear_n;
            d["drive_force_n"] = f.drive_force_n;
            d["air_drag_n"] = f.air_drag_n;
            d["rolling_resistance_n"] = f.rolling_resistance_n;
            return d;
          },
          py::arg("z"), py::arg("u"))
      .def_property_readonly("understeer_gradient", &vehicle::BicycleModel::understeerGradient)
      .def_property_readonly("critical_speed", &vehicle::BicycleModel::criticalSpeed);
}

void bindFourWheel(py::module_& m) {
  py::class_<vehicle::FourWheelState>(m, "FourWheelState", "The four-wheel plant's state.")
      .def_readwrite("z", &vehicle::FourWheelState::z)
      .def_readwrite("omega", &vehicle::FourWheelState::omega)
      .def_readwrite("sig_c", &vehicle::FourWheelState::sig_c)
      .def_readwrite("roll_rad", &vehicle::FourWheelState::roll_rad)
      .def_readwrite("roll_rate_rad_s", &vehicle::FourWheelState::roll_rate_rad_s)
      .def_readwrite("steer_rad", &vehicle::FourWheelState::steer_rad)
      .def_readwrite("time_s", &vehicle::FourWheelState::time_s)
      .def_property_readonly("gear",
                             [](const vehicle::FourWheelState& x) { return x.gearbox.gear; })
      .def("copy", [](const vehicle::FourWheelState& x) { return x; })
      .def("__copy__", [](const vehicle::FourWheelState& x) { return x; })
      .def("__deepcopy__", [](const vehicle::FourWheelState& x, py::dict) { return x; });

  py::class_<vehicle::FourWheelModel>(
      m, "FourWheelModel",
      "The four-wheel plant (thesis section 2.3; docs/four_wheel_plant.md), stepped at dt_s.")
      .def(py::init([](const VehicleParams& p, const std::string& heading, double dt_s,
                       const std::string& load_transfer, double road_friction,
                       double steering_rate_override_rad_s) {
             vehicle::FourWheelOptions o;
             o.heading = headingFrom(heading);
             o.dt_s = dt_s;
             o.load_transfer = loadTransferFrom(load_transfer);
             o.road_friction = road_friction;
             o.steering_rate_override_rad_s = steering_rate_override_rad_s;
             return vehicle::FourWheelModel(p, o);
           }),
           py::arg("vehicle"), py::arg("heading") = "yaw_rate_state", py::arg("dt_s") = 1e-3,
           py::arg("load_transfer") = "vehicle", py::arg("road_friction") = 1.0,
           py::arg("steering_rate_override_rad_s") = 0.0)
      .def("initial_state", &vehicle::FourWheelModel::initialState, py::arg("z0"),
           "The state at chassis state z0, wheels rolling without slip, in the gear for v_x.")
      .def(
          "step",
          [](const vehicle::FourWheelModel& model, vehicle::FourWheelState& x, double throttle,
             double brake, double steer_cmd_rad, std::optional<double> dt_s) {
            const vehicle::FourWheelInput u{throttle, brake, steer_cmd_rad};
            vehicle::FourWheelDiagnostics diag;
            const double dt = dt_s ? *dt_s : model.options().dt_s;
            const auto status = model.step(x, u, dt, &diag);
            if (status != vehicle::PlantStatus::kOk) {
              raiseError("FourWheelModel.step: dt_s = " + std::to_string(dt) +
                         " is not allowed; allowed: (0, " + std::to_string(model.maxStableStepS()) +
                         "] s");
            }
            return diagnosticsDict(diag);
          },
          py::arg("state"), py::arg("throttle") = 0.0, py::arg("brake") = 0.0,
          py::arg("steer_cmd_rad") = 0.0, py::arg("dt_s") = py::none(),
          "Steps `state` in place by dt_s (default: the model's) and returns the step's "
          "diagnostics as a dict.")
      .def("wheel_loads", &vehicle::FourWheelModel::wheelLoads, py::arg("state"),
           "Wheel loads [FL, FR, RL, RR] [N].")
      .def_property_readonly("max_stable_step_s", &vehicle::FourWheelModel::maxStableStepS)
      .def_property_readonly("static_load_front_n", &vehicle::FourWheelModel::staticLoadFrontN)
      .def_property_readonly("static_load_rear_n", &vehicle::FourWheelModel::staticLoadRearN);
}

}  // namespace

void bindVehicle(py::module_& m) {
  py::class_<VehicleParams>(m, "Vehicle", "A vehicle parameter set (vehicles/*.yaml).")
      .def_readonly("name", &VehicleParams::name)
      .def_property_readonly("mass_kg", [](const VehicleParams& v) { return v.chassis.mass_kg; })
      .def_property_readonly("wheelbase_m",
                             [](const VehicleParams& v) { return v.chassis.wheelbase(); })
      .def_property_readonly("lf_m", [](const VehicleParams& v) { return v.chassis.lf_m; })
      .def_property_readonly("lr_m", [](const VehicleParams& v) { return v.chassis.lr_m; })
      .def_property_readonly("width_m", [](const VehicleParams& v) { return v.chassis.width_m; })
      .def("__repr__",
           [](const VehicleParams& v) { return "<truckmpc.Vehicle '" + v.name + "'>"; });
  m.def("load_vehicle", &vehicle::loadVehicleFile, py::arg("path"),
        "Loads and validates a vehicle file; bad input raises truckmpc.Error naming the file "
        "and the field.");
  m.def("default_truck", &vehicle::loadDefaultTruck,
        "The thesis truck (vehicles/thesis_truck.yaml).");
  bindBicycle(m);
  bindFourWheel(m);
}

}  // namespace truckmpc::python
