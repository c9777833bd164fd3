// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// truckmpc.QpProblem, QpSettings, QpResult, solve_qp, read_qps, write_qps.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <limits>
#include <optional>
#include <string>

#include "bindings.hpp"
#include "truckmpc/qp/qp_solver.hpp"
#include "truckmpc/qp/qps_file.hpp"

namespace truckmpc::python {

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using qp::QpProblem;

// Fills what the caller left out with "no constraint" of the right size, and checks the sizes:
// a wrong size would otherwise be kInvalidInput without saying which array.
void completeProblem(QpProblem& p) {
  const auto n = p.H.rows();
  const double inf = std::numeric_limits<double>::infinity();
  auto need = [](bool ok, const std::string& what) {
    if (!ok) raiseError("QpProblem: " + what);
  };
  need(p.H.cols() == n, "H must be square (n x n), got " + std::to_string(p.H.rows()) + " x " +
                            std::to_string(p.H.cols()));
  if (p.f.size() == 0 && n > 0) p.f = VectorXd::Zero(n);
  if (p.A_eq.size() == 0) p.A_eq.resize(0, n);
  if (p.b_eq.size() == 0) p.b_eq.resize(p.A_eq.rows());
  if (p.C.size() == 0) p.C.resize(0, n);
  if (p.l_c.size() == 0) p.l_c = VectorXd::Constant(p.C.rows(), -inf);
  if (p.u_c.size() == 0) p.u_c = VectorXd::Constant(p.C.rows(), inf);
  if (p.l.size() == 0) p.l = VectorXd::Constant(n, -inf);
  if (p.u.size() == 0) p.u = VectorXd::Constant(n, inf);
  const std::string ns = std::to_string(n);
  need(p.f.size() == n, "f must have n = " + ns + " entries");
  need(p.A_eq.cols() == n, "A_eq must have n = " + ns + " columns");
  need(p.b_eq.size() == p.A_eq.rows(), "b_eq must have one entry per row of A_eq");
  need(p.C.cols() == n, "C must have n = " + ns + " columns");
  need(p.l_c.size() == p.C.rows() && p.u_c.size() == p.C.rows(),
       "l_c and u_c must have one entry per row of C");
  need(p.l.size() == n && p.u.size() == n, "l and u must have n = " + ns + " entries");
}

py::dict workingSetDict(const qp::WorkingSet& w) {
  auto sides = [](const std::vector<qp::ActiveSide>& v) {
    py::list out;
    for (auto s : v) out.append(static_cast<int>(s));
    return out;
  };
  py::dict d;
  d["rows"] = sides(w.rows);
  d["bounds"] = sides(w.bounds);
  return d;
}

}  // namespace

void bindQp(py::module_& m) {
  py::class_<qp::QpSettings>(m, "QpSettings",
                             "Settings of the QP solver (include/truckmpc/qp/qp_solver.hpp); "
                             "keywords set fields, e.g. QpSettings(max_iterations=50).")
      .def(py::init([](const py::kwargs& kw) {
        qp::QpSettings s;
        py::object o = py::cast(s);
        setFromKwargs(o, kw, "QpSettings");
        return o.cast<qp::QpSettings>();
      }))
      .def_readwrite("primal_tolerance", &qp::QpSettings::primal_tolerance)
      .def_readwrite("dual_tolerance", &qp::QpSettings::dual_tolerance)
      .def_readwrite("stationarity_tolerance", &qp::QpSettings::stationarity_tolerance)
      .def_readwrite("inaccurate_factor", &qp::QpSettings::inaccurate_factor)
      .def_readwrite("max_iterations", &qp::QpSettings::max_iterations)
      .def_readwrite("linear_dependence_tolerance", &qp::QpSettings::linear_dependence_tolerance)
      .def_readwrite("direction_tolerance", &qp::QpSettings::direction_tolerance)
      .def_readwrite("dependent_equality_tolerance", &qp::QpSettings::dependent_equality_tolerance)
      .def_readwrite("singular_tolerance", &qp::QpSettings::singular_tolerance)
      .def_readwrite("proximal_rho", &qp::QpSettings::proximal_rho)
      .def_readwrite("proximal_rho_max", &qp::QpSettings::proximal_rho_max)
      .def_readwrite("proximal_tolerance", &qp::QpSettings::proximal_tolerance)
      .def_readwrite("max_proximal_iterations", &qp::QpSettings::max_proximal_iterations)
      .def_readwrite("unbounded_tolerance", &qp::QpSettings::unbounded_tolerance)
      .def_readwrite("time_limit_s", &qp::QpSettings::time_limit_s)
      .def_readwrite("infinity", &qp::QpSettings::infinity)
      .def("validate", &qp::QpSettings::validate);

  py::class_<QpProblem>(m, "QpProblem",
                        "min 1/2 x'Hx + f'x + objective_constant s.t. A_eq x = b_eq, "
                        "l_c <= C x <= u_c, l <= x <= u. Omitted arrays mean no constraint.")
      .def(py::init([](const MatrixXd& H, std::optional<VectorXd> f, std::optional<MatrixXd> C,
                       std::optional<VectorXd> l_c, std::optional<VectorXd> u_c,
                       std::optional<VectorXd> l, std::optional<VectorXd> u,
                       std::optional<MatrixXd> A_eq, std::optional<VectorXd> b_eq,
                       double objective_constant) {
             QpProblem p;
             p.H = H;
             if (f) p.f = *f;
             if (C) p.C = *C;
             if (l_c) p.l_c = *l_c;
             if (u_c) p.u_c = *u_c;
             if (l) p.l = *l;
             if (u) p.u = *u;
             if (A_eq) p.A_eq = *A_eq;
             if (b_eq) p.b_eq = *b_eq;
             p.objective_constant = objective_constant;
             completeProblem(p);
             return p;
           }),
           py::arg("H"), py::arg("f") = py::none(), py::arg("C") = py::none(),
           py::arg("l_c") = py::none(), py::arg("u_c") = py::none(), py::arg("l") = py::none(),
           py::arg("u") = py::none(), py::arg("A_eq") = py::none(), py::arg("b_eq") = py::none(),
           py::arg("objective_constant") = 0.0)
      .def_readwrite("H", &QpProblem::H)
      .def_readwrite("f", &QpProblem::f)
      .def_readwrite("A_eq", &QpProblem::A_eq)
      .def_readwrite("b_eq", &QpProblem::b_eq)
      .def_readwrite("C", &QpProblem::C)
      .def_readwrite("l_c", &QpProblem::l_c)
      .def_readwrite("u_c", &QpProblem::u_c)
      .def_readwrite("l", &QpProblem::l)
      .def_readwrite("u", &QpProblem::u)
      .def_readwrite("objective_constant", &QpProblem::objective_constant)
      .def_property_readonly("n", &QpProblem::numVariables)
      .def_property_readonly("n_eq", &QpProblem::numEqualities)
      .def_property_readonly("n_ineq", &QpProblem::numInequalities);

  py::class_<qp::QpResult>(m, "QpResult",
                           "The result of solve_qp (multipliers: H x + f + "
                           "A_eq'y_eq + C'y_c + y_bounds = 0).")
      .def_property_readonly("status", [](const qp::QpResult& r) { return qp::toString(r.status); })
      .def_readonly("x", &qp::QpResult::x)
      .def_readonly("y_eq", &qp::QpResult::y_eq)
      .def_readonly("y_c", &qp::QpResult::y_c)
      .def_readonly("y_bounds", &qp::QpResult::y_bounds)
      .def_readonly("objective", &qp::QpResult::objective)
      .def_readonly("primal_residual", &qp::QpResult::primal_residual)
      .def_readonly("dual_residual", &qp::QpResult::dual_residual)
      .def_readonly("iterations", &qp::QpResult::iterations)
      .def_readonly("proximal_iterations", &qp::QpResult::proximal_iterations)
      .def_readonly("setup_time_us", &qp::QpResult::setup_time_us)
      .def_readonly("solve_time_us", &qp::QpResult::solve_time_us)
      .def_property_readonly(
          "working_set", [](const qp::QpResult& r) { return workingSetDict(r.working_set); },
          "active side of each row of C and each bound: 0 inactive, 1 lower, 2 upper");

  m.def(
      "solve_qp",
      [](QpProblem problem, const qp::QpSettings& settings) {
        completeProblem(problem);
        settings.validate();
        qp::QpSolver solver(problem.numVariables(), problem.numEqualities(),
                            problem.numInequalities(), settings);
        qp::QpResult result;
        {
          py::gil_scoped_release release;
          result = solver.solve(problem);
        }
        return result;
      },
      py::arg("problem"), py::arg("settings") = qp::QpSettings(),
      "Solves a QpProblem with truckmpc's dual active-set solver (cold start).");

  py::class_<qp::QpsModel>(m, "QpsModel", "A QP read from a QPS file and its NAME.")
      .def_readonly("name", &qp::QpsModel::name)
      .def_readonly("problem", &qp::QpsModel::problem);
  m.def("read_qps", &qp::readQpsFile, py::arg("path"),
        "Reads a QPS file (QUADOBJ or QMATRIX); a malformed file raises truckmpc.Error "
        "'<file>:<line>: <what>'.");
  m.def(
      "write_qps",
      [](const std::string& path, QpProblem problem, const std::string& name) {
        completeProblem(problem);
        qp::writeQpsFile(path, problem, name);
      },
      py::arg("path"), py::arg("problem"), py::arg("name") = "TRUCKMPC",
      "Writes a QpProblem as a QPS file (atomically).");
}

}  // namespace truckmpc::python
