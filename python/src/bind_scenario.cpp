// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// truckmpc.load_scenario, ScenarioFile, ScenarioRun, RunSpec, run, RunResult.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <optional>
#include <string>
#include <vector>

#include "bindings.hpp"
#include "truckmpc/io/run_output.hpp"
#include "truckmpc/io/scenario_file.hpp"
#include "truckmpc/sim/simulator.hpp"

namespace truckmpc::python {

namespace {

// A finished run with the scenario run it came from (summary.json needs both).
struct RunOutcome {
  io::ScenarioRun run;
  sim::RunResult result;
};

sim::PlantKind plantFrom(const std::string& s) {
  if (s == "bicycle") return sim::PlantKind::kBicycle;
  if (s == "four-wheel" || s == "four_wheel") return sim::PlantKind::kFourWheel;
  raiseError("plant: '" + s + "' is not allowed; allowed: bicycle, four-wheel");
}

RunOutcome simulate(io::ScenarioRun run) {
  RunOutcome out{std::move(run), {}};
  out.result = sim::run(out.run.vehicle, out.run.trajectory, out.run.spec);
  return out;
}

// The columns of trace.csv (io::traceCsv), plus the wall-clock controller_step_us of timing.csv.
py::dict traceArrays(const sim::RunResult& r) {
  const auto n = static_cast<py::ssize_t>(r.trace.size());
  py::dict d;
  auto column = [&](const char* name, auto get) {
    using T = decltype(get(r.trace.front()));
    py::array_t<T> a(n);
    auto v = a.template mutable_unchecked<1>();
    for (py::ssize_t i = 0; i < n; ++i) v(i) = get(r.trace[static_cast<std::size_t>(i)]);
    d[name] = a;
  };
  using Row = sim::TraceRow;
  if (n == 0) {
    // Empty arrays with the right names (a run without control steps).
    for (const char* c : {"t_s",
                          "X_m",
                          "Y_m",
                          "psi_rad",
                          "vx_mps",
                          "vy_mps",
                          "yaw_rate_rad_s",
                          "X_ref_m",
                          "Y_ref_m",
                          "psi_ref_rad",
                          "vx_ref_mps",
                          "yaw_rate_ref_rad_s",
                          "a_cmd_mps2",
                          "delta_cmd_rad",
                          "a_ref_mps2",
                          "delta_ref_rad",
                          "lateral_error_m",
                          "longitudinal_error_m",
                          "lateral_accel_mps2",
                          "long_accel_mps2",
                          "gap_m",
                          "d_safe_m",
                          "qp_status",
                          "qp_iterations",
                          "fallback",
                          "gear",
                          "in_manoeuvre",
                          "controller_step_us"})
      d[c] = py::array_t<double>(0);
    return d;
  }
  column("t_s", [](const Row& w) { return w.t_s; });
  column("X_m", [](const Row& w) { return w.z[kX]; });
  column("Y_m", [](const Row& w) { return w.z[kY]; });
  column("psi_rad", [](const Row& w) { return w.z[kPsi]; });
  column("vx_mps", [](const Row& w) { return w.z[kVx]; });
  column("vy_mps", [](const Row& w) { return w.z[kVy]; });
  column("yaw_rate_rad_s", [](const Row& w) { return w.z[kYawRate]; });
  column("X_ref_m", [](const Row& w) { return w.z_ref[kX]; });
  column("Y_ref_m", [](const Row& w) { return w.z_ref[kY]; });
  column("psi_ref_rad", [](const Row& w) { return w.z_ref[kPsi]; });
  column("vx_ref_mps", [](const Row& w) { return w.z_ref[kVx]; });
  column("yaw_rate_ref_rad_s", [](const Row& w) { return w.z_ref[kYawRate]; });
  column("a_cmd_mps2", [](const Row& w) { return w.u[kAccel]; });
  column("delta_cmd_rad", [](const Row& w) { return w.u[kSteer]; });
  column("a_ref_mps2", [](const Row& w) { return w.u_ref[kAccel]; });
  column("delta_ref_rad", [](const Row& w) { return w.u_ref[kSteer]; });
  column("lateral_error_m", [](const Row& w) { return w.lateral_error_m; });
  column("longitudinal_error_m", [](const Row& w) { return w.longitudinal_error_m; });
  column("lateral_accel_mps2", [](const Row& w) { return w.lateral_accel_mps2; });
  column("long_accel_mps2", [](const Row& w) { return w.long_accel_mps2; });
  column("gap_m", [](const Row& w) { return w.gap_m; });
  column("d_safe_m", [](const Row& w) { return w.d_safe_m; });
  column("qp_status", [](const Row& w) { return w.qp_status; });
  column("qp_iterations", [](const Row& w) { return w.qp_iterations; });
  column("fallback", [](const Row& w) { return w.fallback; });
  column("gear", [](const Row& w) { return w.gear; });
  column("in_manoeuvre", [](const Row& w) { return w.in_manoeuvre; });
  column("controller_step_us", [](const Row& w) { return w.controller_step_us; });
  return d;
}

void bindSpec(py::module_& m) {
  py::class_<sim::RunSpec>(m, "RunSpec", "Everything that defines one closed-loop run.")
      .def_readwrite("name", &sim::RunSpec::name)
      .def_property(
          "plant", [](const sim::RunSpec& s) { return sim::toString(s.plant); },
          [](sim::RunSpec& s, const std::string& p) { s.plant = plantFrom(p); })
      .def_readwrite("duration_s", &sim::RunSpec::duration_s)
      .def_readwrite("bicycle_dt_s", &sim::RunSpec::bicycle_dt_s)
      .def_readwrite("cruise_lookahead_s", &sim::RunSpec::cruise_lookahead_s)
      .def_readwrite("steering_actuator_rate_rad_s", &sim::RunSpec::steering_actuator_rate_rad_s)
      .def_readwrite("position_noise_std_m", &sim::RunSpec::position_noise_std_m)
      .def_readwrite("seed", &sim::RunSpec::seed)
      .def_property(
          "estimator", [](const sim::RunSpec& s) { return sim::toString(s.estimator); },
          [](sim::RunSpec& s, const std::string& e) {
            if (e == "ekf") {
              s.estimator = sim::EstimatorKind::kEkf;
            } else if (e == "ekf_dynamic") {
              s.estimator = sim::EstimatorKind::kEkfDynamic;
            } else if (e == "kalman" || e == "odometry_kalman") {
              s.estimator = sim::EstimatorKind::kOdometryKalman;
            } else if (e == "none") {
              s.estimator = sim::EstimatorKind::kNone;
            } else {
              throw py::value_error("RunSpec.estimator: '" + e +
                                    "' is not one of ekf, ekf_dynamic, kalman, none");
            }
          })
      .def_readwrite("odometry_std_mps", &sim::RunSpec::odometry_std_mps)
      .def_readwrite("initial_lateral_offset_m", &sim::RunSpec::initial_lateral_offset_m)
      .def_readwrite("vehicles_prediction_scripted", &sim::RunSpec::vehicles_prediction_scripted)
      .def_readwrite("retime_behind_vehicle", &sim::RunSpec::retime_behind_vehicle)
      .def_readwrite("replan_reference", &sim::RunSpec::replan_reference)
      .def_readwrite("controller", &sim::RunSpec::controller)
      .def_property_readonly("num_vehicles",
                             [](const sim::RunSpec& s) { return s.vehicles.size(); })
      .def("validate", &sim::RunSpec::validate);
}

void bindRuns(py::module_& m) {
  py::class_<io::ScenarioRun>(m, "ScenarioRun",
                              "One resolved run of a scenario file (one variant, one plant).")
      .def_readonly("scenario", &io::ScenarioRun::scenario)
      .def_readonly("variant", &io::ScenarioRun::variant)
      .def_readonly("road_type", &io::ScenarioRun::road_type)
      .def_readonly("road_note", &io::ScenarioRun::road_note)
      .def_readwrite("vehicle", &io::ScenarioRun::vehicle)
      .def_readwrite("spec", &io::ScenarioRun::spec,
                     "the run's RunSpec; edit it (e.g. spec.controller.r_diag) before run()")
      .def_property_readonly("name", [](const io::ScenarioRun& r) { return r.spec.name; })
      .def_property_readonly("plant",
                             [](const io::ScenarioRun& r) { return sim::toString(r.spec.plant); })
      .def("__repr__",
           [](const io::ScenarioRun& r) { return "<truckmpc.ScenarioRun '" + r.spec.name + "'>"; });

  py::class_<io::ScenarioFile>(m, "ScenarioFile", "A loaded scenario file: its runs.")
      .def_readonly("name", &io::ScenarioFile::name)
      .def_readonly("description", &io::ScenarioFile::description)
      .def_readonly("path", &io::ScenarioFile::path)
      .def_readwrite("runs", &io::ScenarioFile::runs);

  m.def(
      "load_scenario",
      [](const std::string& path, std::optional<std::string> plant, int horizon,
         std::optional<long long> seed, const std::string& variant, const std::string& vehicle) {
        io::ScenarioOverrides ov;
        if (plant) ov.plants = {plantFrom(*plant)};
        if (horizon < 0 || horizon > 200) {
          raiseError("horizon: " + std::to_string(horizon) + " is not allowed; allowed: 1..200");
        }
        ov.horizon = horizon;
        if (seed) {
          if (*seed < 0) {
            raiseError("seed: " + std::to_string(*seed) +
                       " is not allowed; allowed: an integer in [0, 9223372036854775807]");
          }
          ov.seed = *seed;
        }
        ov.variant = variant;
        ov.vehicle_file = vehicle;
        return io::loadScenarioFile(path, ov);
      },
      py::arg("path"), py::arg("plant") = py::none(), py::arg("horizon") = 0,
      py::arg("seed") = py::none(), py::arg("variant") = "", py::arg("vehicle") = "",
      "Loads, validates and resolves a scenario file as `truckmpc run` does (plant: 'bicycle' or "
      "'four-wheel', horizon 0 = the file's, variant '' = all, vehicle: a vehicle file replacing "
      "the scenario's). Bad input raises truckmpc.Error with the CLI's message.");
}

void bindResult(py::module_& m) {
  py::class_<RunOutcome>(m, "RunResult", "The outcome of one run.")
      .def_property_readonly("name", [](const RunOutcome& o) { return o.result.spec.name; })
      .def_property_readonly("end", [](const RunOutcome& o) { return sim::toString(o.result.end); })
      .def_readonly("run", &RunOutcome::run)
      .def(
          "summary_json",
          [](const RunOutcome& o, int indent) { return io::summaryJson(o.run, o.result, indent); },
          py::arg("indent") = 2, "summary.json's text (deterministic)")
      .def(
          "timing_json",
          [](const RunOutcome& o, int indent) { return io::timingJson(o.run, o.result, indent); },
          py::arg("indent") = 2, "timing.json's text (wall-clock figures)")
      .def(
          "trace_csv", [](const RunOutcome& o) { return io::traceCsv(o.result); },
          "trace.csv's text (deterministic)")
      .def(
          "trace_arrays", [](const RunOutcome& o) { return traceArrays(o.result); },
          "the trace as a dict of column -> numpy array (trace.csv's columns at full precision, "
          "plus controller_step_us)")
      .def_property_readonly(
          "qp_failure_rate",
          [](const RunOutcome& o) { return io::qpFailureRate(o.result.metrics); })
      .def(
          "write",
          [](const RunOutcome& o, const std::string& dir) {
            io::writeRunOutputs(dir, o.run, o.result);
          },
          py::arg("dir"),
          "Writes dir/summary.json, trace.csv, timing.json and timing.csv, as `truckmpc run`.");

  m.def(
      "run",
      [](const io::ScenarioRun& run) {
        io::ScenarioRun copy = run;
        py::gil_scoped_release release;
        return simulate(std::move(copy));
      },
      py::arg("run"), "Simulates one ScenarioRun (the GIL is released meanwhile).");
  m.def(
      "run_all",
      [](const std::vector<io::ScenarioRun>& runs) {
        std::vector<RunOutcome> out;
        py::gil_scoped_release release;
        out.reserve(runs.size());
        for (const auto& r : runs) out.push_back(simulate(r));
        return out;
      },
      py::arg("runs"), "Simulates every run in order (the GIL is released meanwhile).");
}

}  // namespace

void bindScenario(py::module_& m) {
  bindSpec(m);
  bindRuns(m);
  bindResult(m);
}

}  // namespace truckmpc::python
