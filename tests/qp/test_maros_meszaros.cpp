// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// Every Maros-Meszaros problem in tests/data/maros_meszaros/ is solved to the published optimum
// (Maros & Meszaros 1999, 8 significant digits, listed in problems.csv).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "truckmpc/qp/qp_solver.hpp"
#include "truckmpc/qp/qps_file.hpp"

namespace truckmpc::qp {
namespace {

struct Published {
  std::string name;
  int n = 0;
  int m = 0;
  double objective = 0.0;
};

std::vector<Published> publishedProblems() {
  std::ifstream in(std::string(TRUCKMPC_TEST_DATA_DIR) + "/maros_meszaros/problems.csv");
  std::vector<Published> out;
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::stringstream ss(line);
    Published p;
    std::string field;
    std::getline(ss, p.name, ',');
    std::getline(ss, field, ',');
    p.n = std::stoi(field);
    std::getline(ss, field, ',');
    p.m = std::stoi(field);
    std::getline(ss, field, ',');
    p.objective = std::stod(field);
    out.push_back(p);
  }
  return out;
}

// Largest violation of A_eq x = b_eq, l_c <= C x <= u_c, l <= x <= u, in the file's units.
double primalInfeasibility(const QpProblem& p, const Eigen::VectorXd& x) {
  double worst = 0.0;
  if (p.numEqualities() > 0) worst = (p.A_eq * x - p.b_eq).cwiseAbs().maxCoeff();
  if (p.numInequalities() > 0) {
    const Eigen::VectorXd cx = p.C * x;
    for (int i = 0; i < p.numInequalities(); ++i) {
      worst = std::max({worst, p.l_c[i] - cx[i], cx[i] - p.u_c[i]});
    }
  }
  for (int j = 0; j < p.numVariables(); ++j)
    worst = std::max({worst, p.l[j] - x[j], x[j] - p.u[j]});
  return worst;
}

class MarosMeszaros : public ::testing::TestWithParam<Published> {};

TEST_P(MarosMeszaros, SolvesToThePublishedOptimum) {
  const Published& ref = GetParam();
  const QpsModel model =
      readQpsFile(std::string(TRUCKMPC_TEST_DATA_DIR) + "/maros_meszaros/" + ref.name + ".QPS");
  const QpProblem& p = model.problem;
  ASSERT_EQ(p.numVariables(), ref.n);
  ASSERT_EQ(p.numEqualities() + p.numInequalities(), ref.m);
  QpSolver solver(p.numVariables(), p.numEqualities(), p.numInequalities());
  const QpResult& r = solver.solve(p);
  ASSERT_EQ(r.status, QpStatus::kSolved) << toString(r.status) << " after " << r.iterations;
  const double rel = std::abs(r.objective - ref.objective) / std::max(1.0, std::abs(ref.objective));
  // The published optima have 8 significant digits: 1e-6 is well above their rounding.
  EXPECT_LE(rel, 1e-6) << "objective " << r.objective << " published " << ref.objective;
  EXPECT_LE(primalInfeasibility(p, r.x), 1e-6);
  RecordProperty("rel_objective_error", std::to_string(rel));
  std::printf("[MM] %-9s n=%4d m=%5d it=%5d prox=%4d time=%9.1fus rel=%.2e infeas=%.2e\n",
              ref.name.c_str(), ref.n, ref.m, r.iterations, r.proximal_iterations, r.solve_time_us,
              rel, primalInfeasibility(p, r.x));
}

INSTANTIATE_TEST_SUITE_P(All, MarosMeszaros, ::testing::ValuesIn(publishedProblems()),
                         [](const ::testing::TestParamInfo<Published>& info) {
                           return info.param.name;
                         });

}  // namespace
}  // namespace truckmpc::qp
