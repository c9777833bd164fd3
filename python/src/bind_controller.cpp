// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// truckmpc.MpcSettings, OtherVehicle, MpcResult, MpcController.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <optional>
#include <string>
#include <vector>

#include "bindings.hpp"
#include "truckmpc/mpc/mpc_controller.hpp"

namespace truckmpc::python {

namespace {

using mpc::MpcResult;
using mpc::MpcSettings;
using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Rows of a (rows x cols) array as fixed-size vectors, checking the shape.
template <typename Vec>
void rowsInto(const RowMatrix& a, Eigen::Index rows, const char* name, std::vector<Vec>& out) {
  if (a.rows() != rows || a.cols() != Vec::RowsAtCompileTime) {
    raiseError(std::string("MpcController.step: ") + name + " must have shape (" +
               std::to_string(rows) + ", " + std::to_string(Vec::RowsAtCompileTime) + "), got (" +
               std::to_string(a.rows()) + ", " + std::to_string(a.cols()) + ")");
  }
  out.resize(static_cast<std::size_t>(rows));
  for (Eigen::Index i = 0; i < rows; ++i) out[static_cast<std::size_t>(i)] = a.row(i).transpose();
}

template <typename Vec>
RowMatrix stacked(const std::vector<Vec>& v) {
  RowMatrix a(static_cast<Eigen::Index>(v.size()), Vec::RowsAtCompileTime);
  for (std::size_t i = 0; i < v.size(); ++i) a.row(static_cast<Eigen::Index>(i)) = v[i].transpose();
  return a;
}

// The controller with the storage the spans of MpcInput point into.
class Controller {
 public:
  Controller(const vehicle::VehicleParams& params, const MpcSettings& settings)
      : controller_(params, settings) {}

  const MpcResult& step(const State& z0, const RowMatrix& z_ref, const RowMatrix& u_ref,
                        const std::optional<Input>& u_prev,
                        const std::vector<mpc::OtherVehicle>& vehicles,
                        bool lateral_velocity_estimated) {
    const Eigen::Index h1 = controller_.settings().horizon + 1;
    rowsInto(z_ref, h1, "z_ref", z_ref_);
    rowsInto(u_ref, h1, "u_ref", u_ref_);
    vehicles_ = vehicles;
    mpc::MpcInput in;
    in.z0 = z0;
    in.z_ref = z_ref_;
    in.u_ref = u_ref_;
    in.u_prev = u_prev ? *u_prev : Input::Zero();
    in.vehicles = vehicles_;
    in.lateral_velocity_estimated = lateral_velocity_estimated;
    py::gil_scoped_release release;
    return controller_.step(in);
  }
  mpc::MpcController& get() { return controller_; }

 private:
  mpc::MpcController controller_;
  std::vector<State> z_ref_;
  std::vector<Input> u_ref_;
  std::vector<mpc::OtherVehicle> vehicles_;
};

py::object kwargsConstructed(py::object o, const py::kwargs& kw, const char* name) {
  setFromKwargs(o, kw, name);
  return o;
}

#define TRUCKMPC_RW(field) .def_readwrite(#field, &MpcSettings::field)

void bindSettings(py::module_& m) {
  py::class_<vehicle::BicycleOptions>(m, "BicycleOptions",
                                      "Prediction model options (heading, integrator, blend).")
      .def_property(
          "heading", [](const vehicle::BicycleOptions& o) { return vehicle::toString(o.heading); },
          [](vehicle::BicycleOptions& o, const std::string& s) {
            if (s == "yaw_rate_state") {
              o.heading = vehicle::HeadingMode::kYawRateState;
            } else if (s == "kinematic") {
              o.heading = vehicle::HeadingMode::kKinematic;
            } else {
              raiseError("heading: '" + s + "' is not allowed; allowed: yaw_rate_state, kinematic");
            }
          })
      .def_property(
          "integrator",
          [](const vehicle::BicycleOptions& o) { return vehicle::toString(o.integrator); },
          [](vehicle::BicycleOptions& o, const std::string& s) {
            if (s == "euler") {
              o.integrator = vehicle::Integrator::kEuler;
            } else if (s == "rk4") {
              o.integrator = vehicle::Integrator::kRk4;
            } else {
              raiseError("integrator: '" + s + "' is not allowed; allowed: euler, rk4");
            }
          })
      .def_readwrite("blend_low_mps", &vehicle::BicycleOptions::blend_low_mps)
      .def_readwrite("blend_high_mps", &vehicle::BicycleOptions::blend_high_mps)
      .def_readwrite("kinematic_tau_s", &vehicle::BicycleOptions::kinematic_tau_s);

  py::class_<MpcSettings>(m, "MpcSettings",
                          "Controller settings (include/truckmpc/mpc/mpc_controller.hpp; defaults: "
                          "thesis tables 5.2 and 5.4). Keywords set fields, e.g. "
                          "MpcSettings(horizon=12).")
      .def(py::init([](const py::kwargs& kw) {
        return kwargsConstructed(py::cast(MpcSettings()), kw, "MpcSettings").cast<MpcSettings>();
      }))
      // clang-format off
      TRUCKMPC_RW(horizon) TRUCKMPC_RW(dt_s) TRUCKMPC_RW(q_diag) TRUCKMPC_RW(qf_diag)
      TRUCKMPC_RW(r_diag) TRUCKMPC_RW(rate_weight_diag) TRUCKMPC_RW(accel_min_mps2)
      TRUCKMPC_RW(accel_max_mps2) TRUCKMPC_RW(steer_max_rad) TRUCKMPC_RW(jerk_max_mps3)
      TRUCKMPC_RW(steer_rate_max_rad_s) TRUCKMPC_RW(state_error_max)
      TRUCKMPC_RW(soft_state_bounds) TRUCKMPC_RW(soft_bound_course) TRUCKMPC_RW(slack_weight_linear)
      TRUCKMPC_RW(slack_weight_quadratic) TRUCKMPC_RW(lateral_accel_limit)
      TRUCKMPC_RW(lateral_accel_max_mps2) TRUCKMPC_RW(lateral_accel_transient)
      TRUCKMPC_RW(lateral_accel_transient_from_mps) TRUCKMPC_RW(lateral_accel_transient_full_mps)
      TRUCKMPC_RW(lateral_accel_steering_step)
      TRUCKMPC_RW(min_distance_m) TRUCKMPC_RW(headway_s) TRUCKMPC_RW(standstill_distance_m)
      TRUCKMPC_RW(lateral_clearance_m) TRUCKMPC_RW(gap_between_bumpers)
      TRUCKMPC_RW(distance_margin_m) TRUCKMPC_RW(terminal_closing_time_s)
      TRUCKMPC_RW(max_vehicles) TRUCKMPC_RW(emergency_braking) TRUCKMPC_RW(emergency_decel_mps2)
      TRUCKMPC_RW(lead_brake_decel_mps2) TRUCKMPC_RW(collision_gap_m) TRUCKMPC_RW(safety_weight)
      TRUCKMPC_RW(safe_distance_weight) TRUCKMPC_RW(comfort_decel_weight)
      TRUCKMPC_RW(standstill_speed_mps) TRUCKMPC_RW(drive_off_speed_mps)
      TRUCKMPC_RW(standstill_hold_decel_mps2) TRUCKMPC_RW(affine_residual)
      TRUCKMPC_RW(prediction_substeps) TRUCKMPC_RW(model) TRUCKMPC_RW(qp)
      TRUCKMPC_RW(warm_start) TRUCKMPC_RW(warm_start_shift)
      TRUCKMPC_RW(riccati_terminal_cost) TRUCKMPC_RW(gap_reference)
      TRUCKMPC_RW(follow_extra_gap_m) TRUCKMPC_RW(follow_extra_headway_s)
      TRUCKMPC_RW(follow_time_constant_s)
      // clang-format on
      .def("validate", &MpcSettings::validate, py::arg("field_prefix") = "",
           "Raises truckmpc.Error naming the field when a value is not allowed.");

  py::class_<mpc::OtherVehicle>(m, "OtherVehicle",
                                "Another vehicle as the controller sees it at one step.")
      .def(py::init([](const py::kwargs& kw) {
        return kwargsConstructed(py::cast(mpc::OtherVehicle()), kw, "OtherVehicle")
            .cast<mpc::OtherVehicle>();
      }))
      .def_readwrite("x_m", &mpc::OtherVehicle::x_m)
      .def_readwrite("y_m", &mpc::OtherVehicle::y_m)
      .def_readwrite("heading_rad", &mpc::OtherVehicle::heading_rad)
      .def_readwrite("speed_mps", &mpc::OtherVehicle::speed_mps)
      .def_readwrite("width_m", &mpc::OtherVehicle::width_m)
      .def_readwrite("length_m", &mpc::OtherVehicle::length_m)
      .def_readwrite("accel_mps2", &mpc::OtherVehicle::accel_mps2)
      .def_readwrite("has_path_coordinates", &mpc::OtherVehicle::has_path_coordinates)
      .def_readwrite("path_s_m", &mpc::OtherVehicle::path_s_m)
      .def_readwrite("path_d_m", &mpc::OtherVehicle::path_d_m);
}

#undef TRUCKMPC_RW

void bindResult(py::module_& m) {
  py::class_<MpcResult>(m, "MpcResult", "The result of one control step (a copy).")
      .def_property_readonly("status", [](const MpcResult& r) { return mpc::toString(r.status); })
      .def_readonly("u", &MpcResult::u)
      .def_property_readonly(
          "z_pred", [](const MpcResult& r) { return stacked(r.z_pred); },
          "predicted states z_0..z_H, shape (H+1, 6)")
      .def_property_readonly(
          "u_pred", [](const MpcResult& r) { return stacked(r.u_pred); },
          "predicted inputs u_0..u_{H-1}, shape (H, 2)")
      .def_property_readonly("qp_status",
                             [](const MpcResult& r) { return qp::toString(r.qp_status); })
      .def_readonly("qp_iterations", &MpcResult::qp_iterations)
      .def_readonly("diagnostics_valid", &MpcResult::diagnostics_valid)
      .def_readonly("active_constraints", &MpcResult::active_constraints)
      .def_readonly("state_slack", &MpcResult::state_slack)
      .def_readonly("lateral_accel_slack", &MpcResult::lateral_accel_slack)
      .def_readonly("distance_constraint_active", &MpcResult::distance_constraint_active)
      .def_readonly("distance_constraint_binding", &MpcResult::distance_constraint_binding)
      .def_readonly("constrained_vehicles", &MpcResult::constrained_vehicles)
      .def_readonly("emergency_braking", &MpcResult::emergency_braking)
      .def_readonly("standstill_hold", &MpcResult::standstill_hold)
      .def_readonly("gap_reference_active", &MpcResult::gap_reference_active)
      .def_readonly("safety_slack", &MpcResult::safety_slack)
      .def_readonly("safe_distance_slack", &MpcResult::safe_distance_slack)
      .def_readonly("fallback", &MpcResult::fallback)
      .def_readonly("objective", &MpcResult::objective)
      .def_property_readonly("timing_us", [](const MpcResult& r) {
        py::dict d;
        d["linearise"] = r.timing.linearise_us;
        d["condense"] = r.timing.condense_us;
        d["constraints"] = r.timing.constraints_us;
        d["solve"] = r.timing.solve_us;
        d["total"] = r.timing.total_us;
        return d;
      });
}

}  // namespace

void bindController(py::module_& m) {
  bindSettings(m);
  bindResult(m);
  py::class_<Controller>(m, "MpcController",
                         "The LTV-MPC of thesis ch. 3 / section 5.2 with the dynamic bicycle "
                         "model as its prediction (docs/controller.md).")
      .def(py::init<const vehicle::VehicleParams&, const MpcSettings&>(), py::arg("vehicle"),
           py::arg("settings") = MpcSettings())
      .def("step", &Controller::step, py::arg("z0"), py::arg("z_ref"), py::arg("u_ref"),
           py::arg("u_prev") = py::none(), py::arg("vehicles") = std::vector<mpc::OtherVehicle>(),
           py::arg("lateral_velocity_estimated") = true, py::return_value_policy::copy,
           "One control step: z0 (6,), z_ref (H+1, 6), u_ref (H+1, 2), u_prev (2,) the input "
           "applied last (default 0), vehicles a list of OtherVehicle, "
           "lateral_velocity_estimated false when z0's v_y is no estimate (MpcInput). Returns an "
           "MpcResult.")
      .def_property_readonly(
          "result", [](Controller& c) { return c.get().result(); }, "the last step's MpcResult")
      .def(
          "predicted_plan",
          [](Controller& c) {
            const auto& r = c.get().result();
            return py::make_tuple(stacked(r.z_pred), stacked(r.u_pred));
          },
          "(z_pred (H+1, 6), u_pred (H, 2)) of the last step")
      .def(
          "last_qp", [](Controller& c) { return c.get().lastQp(); },
          "a copy of the last step's QpProblem (its variables: the input errors, then slacks)")
      .def_property_readonly("prediction_matrix",
                             [](Controller& c) { return c.get().predictionMatrix(); })
      .def_property_readonly("free_response", [](Controller& c) { return c.get().freeResponse(); })
      .def_property_readonly("num_qp_variables",
                             [](Controller& c) { return c.get().numQpVariables(); })
      .def_property_readonly("num_qp_rows", [](Controller& c) { return c.get().numQpRows(); })
      .def_property_readonly("settings", [](Controller& c) { return c.get().settings(); })
      .def("reset", [](Controller& c) { c.get().reset(); });
}

}  // namespace truckmpc::python
