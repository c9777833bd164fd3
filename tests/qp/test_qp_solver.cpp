// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// QpSolver against independent references: planted solutions and KKT residuals of seeded random
// QPs of MPC size, ALGLIB's dense interior-point QP solver, the statuses on infeasible, invalid
// and iteration-limited problems, warm = cold on a slowly varying sequence, and zero heap
// allocations in solve().
#include <gtest/gtest.h>
#include <libalglib/optimization.h>

#include <Eigen/Dense>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <new>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "truckmpc/qp/qp_solver.hpp"
#include "truckmpc/qp/qps_file.hpp"

#include "support/alloc_counter.hpp"
#include "support/qp_kkt.hpp"
void operator delete(void* p, std::size_t, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept {
  std::free(p);
}

namespace truckmpc::qp {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct PlantedQp {
  QpProblem problem;
  Eigen::VectorXd x_star;  ///< the planted (unique) solution
  double condition = 0.0;  ///< condition number of H
};

/// A strictly convex QP with n variables, n_eq equalities and m rows whose unique solution is a
/// chosen x*: about n/4 rows active (half at each side), n/8 bounds active, strictly positive
/// multipliers on them (strict complementarity), every inactive row and bound satisfied with a
/// margin. H = V diag(lambda) V' with lambda log-spaced over [1/sqrt(cond), sqrt(cond)].
inline PlantedQp plantedQp(int n, int n_eq, int m, double cond, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto randn = [&](int rows, int cols) {
    Eigen::MatrixXd a(rows, cols);
    for (int j = 0; j < cols; ++j)
      for (int i = 0; i < rows; ++i) a(i, j) = normal(rng);
    return a;
  };
  const double inf = std::numeric_limits<double>::infinity();
  PlantedQp out;
  QpProblem& p = out.problem;
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(randn(n, n));
  const Eigen::MatrixXd v = qr.householderQ();
  Eigen::VectorXd lambda(n);
  for (int i = 0; i < n; ++i) lambda[i] = std::pow(cond, (i / double(std::max(1, n - 1))) - 0.5);
  p.H = v * lambda.asDiagonal() * v.transpose();
  p.H = 0.5 * (p.H + p.H.transpose()).eval();
  out.condition = cond;
  out.x_star = randn(n, 1);
  p.A_eq = randn(n_eq, n);
  p.b_eq = p.A_eq * out.x_star;
  p.C = randn(m, n);
  const Eigen::VectorXd cx = p.C * out.x_star;
  p.l_c.resize(m);
  p.u_c.resize(m);
  Eigen::VectorXd y_c = Eigen::VectorXd::Zero(m);
  const int active_rows = std::max(1, n / 4);
  for (int i = 0; i < m; ++i) {
    const double margin = 0.1 + unit(rng);
    if (i < active_rows) {  // active: one side at c'x*, multiplier >= 0.1 in magnitude
      const bool upper = i % 2 == 0;
      const double mult = 0.1 + unit(rng);
      p.u_c[i] = upper ? cx[i] : (unit(rng) < 0.5 ? inf : cx[i] + margin);
      p.l_c[i] = upper ? (unit(rng) < 0.5 ? -inf : cx[i] - margin) : cx[i];
      y_c[i] = upper ? mult : -mult;
    } else {
      const double kind = unit(rng);
      p.l_c[i] = kind < 0.33 ? -inf : cx[i] - margin;
      p.u_c[i] = kind > 0.66 ? inf : cx[i] + margin + unit(rng);
      if (kind >= 0.33 && kind <= 0.66) p.u_c[i] = cx[i] + margin;
    }
  }
  p.l.resize(n);
  p.u.resize(n);
  Eigen::VectorXd y_b = Eigen::VectorXd::Zero(n);
  const int active_bounds = std::max(1, n / 8);
  for (int j = 0; j < n; ++j) {
    const double margin = 0.1 + unit(rng);
    if (j < active_bounds) {
      const bool upper = j % 2 == 1;
      const double mult = 0.1 + unit(rng);
      p.l[j] = upper ? out.x_star[j] - margin : out.x_star[j];
      p.u[j] = upper ? out.x_star[j] : out.x_star[j] + margin;
      y_b[j] = upper ? mult : -mult;
    } else {
      p.l[j] = unit(rng) < 0.3 ? -inf : out.x_star[j] - margin;
      p.u[j] = unit(rng) < 0.3 ? inf : out.x_star[j] + margin;
    }
  }
  const Eigen::VectorXd y_eq = randn(n_eq, 1);
  // Stationarity H x* + f + A_eq' y_eq + C' y_c + y_b = 0 defines f.
  p.f = -(p.H * out.x_star + p.A_eq.transpose() * y_eq + p.C.transpose() * y_c + y_b);
  p.objective_constant = 0.5;
  return out;
}

struct AlglibSolution {
  int termination = 0;
  Eigen::VectorXd x;
  double objective = 0.0;
};

// ALGLIB's dense interior-point method (minqpsetalgodenseipm) on the same QP, with stopping
// tolerance eps.
AlglibSolution solveWithAlglib(const QpProblem& p, double eps) {
  const int n = p.numVariables();
  const int n_eq = p.numEqualities();
  const int m = p.numInequalities();
  const Eigen::MatrixXd h = p.H.selfadjointView<Eigen::Lower>();
  alglib::real_2d_array a;
  a.setlength(n, n);
  alglib::real_1d_array b, bndl, bndu;
  b.setlength(n);
  bndl.setlength(n);
  bndu.setlength(n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) a[i][j] = h(i, j);
    b[i] = p.f[i];
    bndl[i] = std::isinf(p.l[i]) ? alglib::fp_neginf : p.l[i];
    bndu[i] = std::isinf(p.u[i]) ? alglib::fp_posinf : p.u[i];
  }
  alglib::minqpstate state;
  alglib::minqpreport report;
  alglib::minqpcreate(n, state);
  alglib::minqpsetquadraticterm(state, a);
  alglib::minqpsetlinearterm(state, b);
  alglib::minqpsetbc(state, bndl, bndu);
  const int k = n_eq + m;
  if (k > 0) {
    alglib::real_2d_array c;
    alglib::real_1d_array al, au;
    c.setlength(k, n);
    al.setlength(k);
    au.setlength(k);
    for (int i = 0; i < k; ++i) {
      for (int j = 0; j < n; ++j) c[i][j] = i < n_eq ? p.A_eq(i, j) : p.C(i - n_eq, j);
      const double lo = i < n_eq ? p.b_eq[i] : p.l_c[i - n_eq];
      const double hi = i < n_eq ? p.b_eq[i] : p.u_c[i - n_eq];
      al[i] = std::isinf(lo) ? alglib::fp_neginf : lo;
      au[i] = std::isinf(hi) ? alglib::fp_posinf : hi;
    }
    alglib::minqpsetlc2dense(state, c, al, au, k);
  }
  alglib::minqpsetscaleautodiag(state);
  alglib::minqpsetalgodenseipm(state, eps);
  alglib::minqpoptimize(state);
  alglib::real_1d_array x;
  alglib::minqpresults(state, x, report);
  AlglibSolution out;
  out.termination = static_cast<int>(report.terminationtype);
  out.x.resize(n);
  for (int i = 0; i < n; ++i) out.x[i] = x[i];
  out.objective = 0.5 * out.x.dot(h * out.x) + p.f.dot(out.x) + p.objective_constant;
  return out;
}

constexpr double kEps = std::numeric_limits<double>::epsilon();

struct RandomCase {
  int n, n_eq, m;
  double cond;
  unsigned seed;
};

std::vector<RandomCase> randomCases() {
  std::vector<RandomCase> cases;
  std::mt19937 rng(20260401);
  for (unsigned k = 0; k < 12; ++k) {
    const int n = 36 + static_cast<int>(rng() % 45);    // 36..80
    const int m = 100 + static_cast<int>(rng() % 401);  // 100..500
    cases.push_back({n, k % 3 == 0 ? 0 : 3, m, k % 2 == 0 ? 1e6 : 1e7, 1000 + k});
  }
  return cases;
}

TEST(QpSolverRandom, PlantedSolutionKktAndAlglibAgree) {
  for (const RandomCase& c : randomCases()) {
    SCOPED_TRACE("n=" + std::to_string(c.n) + " m=" + std::to_string(c.m) +
                 " cond=" + std::to_string(c.cond) + " seed=" + std::to_string(c.seed));
    const PlantedQp planted = plantedQp(c.n, c.n_eq, c.m, c.cond, c.seed);
    const QpProblem& p = planted.problem;
    QpSolver solver(c.n, c.n_eq, c.m);
    const QpResult& r = solver.solve(p);
    ASSERT_EQ(r.status, QpStatus::kSolved) << toString(r.status);
    EXPECT_EQ(r.proximal_iterations, 0);  // H is positive definite
    const double xs = std::max(1.0, planted.x_star.cwiseAbs().maxCoeff());
    // Forward error of a backward-stable solve: condition number times unit roundoff, times n
    // for the accumulation in the products (the active set is well conditioned by construction:
    // random dense rows).
    const double x_tol = planted.condition * kEps * c.n * xs;
    EXPECT_LE((r.x - planted.x_star).cwiseAbs().maxCoeff(), x_tol);
    // KKT residuals, computed here from x and y alone.
    const KktResiduals kkt = kktResiduals(p, r);
    const Eigen::MatrixXd h = p.H.selfadjointView<Eigen::Lower>();
    const double scale = std::max(
        {1.0, h.cwiseAbs().maxCoeff() * r.x.cwiseAbs().maxCoeff(), p.f.cwiseAbs().maxCoeff()});
    EXPECT_LE(kkt.stationarity, planted.condition * kEps * c.n * scale);
    // primal: the solver's tolerance 1e-9 on unit-norm rows; a row has norm <= sqrt(n) * max |c|.
    const double row_norm = std::sqrt(c.n) * p.C.cwiseAbs().maxCoeff();
    EXPECT_LE(kkt.primal, 1e-9 * row_norm * std::max(1.0, p.u_c.cwiseAbs().minCoeff()) + 1e-12);
    EXPECT_EQ(kkt.dual, 0.0);  // no multiplier on an infinite side, exactly
    EXPECT_LE(kkt.complementarity, 1e-9 * row_norm * scale);
    // ALGLIB, an interior-point method stopped at eps: the objective agrees to the duality gap
    // it leaves (eps relative, up to a factor for its scaling), the solution to what strong
    // convexity allows from that objective error: ||dx||^2 <= 2 d_obj / lambda_min(H).
    const double eps = 1e-10;
    const AlglibSolution al = solveWithAlglib(p, eps);
    ASSERT_GT(al.termination, 0);
    const double obj_tol = 100.0 * eps * std::max(1.0, std::abs(r.objective));
    EXPECT_NEAR(al.objective, r.objective, obj_tol);
    const double lambda_min = 1.0 / std::sqrt(planted.condition);
    EXPECT_LE((al.x - r.x).norm(), std::sqrt(2.0 * obj_tol / lambda_min));
    EXPECT_NEAR(r.objective,
                0.5 * planted.x_star.dot(h * planted.x_star) + p.f.dot(planted.x_star) +
                    p.objective_constant,
                1e-9 * std::max(1.0, std::abs(r.objective)));
    std::printf(
        "[random] n=%d m=%d neq=%d cond=%.0e it=%d |x-x*|=%.2e kkt(s=%.1e p=%.1e c=%.1e) "
        "|obj-alglib|/|obj|=%.2e |x-x_alglib|=%.2e\n",
        c.n, c.m, c.n_eq, c.cond, r.iterations, (r.x - planted.x_star).cwiseAbs().maxCoeff(),
        kkt.stationarity, kkt.primal, kkt.complementarity,
        std::abs(al.objective - r.objective) / std::max(1.0, std::abs(r.objective)),
        (al.x - r.x).norm());
  }
}

// Every active row duplicated (a linearly dependent pair each) and a degenerate vertex: the
// solution is unchanged.
TEST(QpSolverRandom, RedundantAndDegenerateConstraints) {
  const PlantedQp planted = plantedQp(40, 2, 120, 1e4, 77);
  QpProblem p = planted.problem;
  const int m = p.numInequalities();
  const int extra = 10;  // rows 0..9 are active in plantedQp (n / 4 = 10)
  Eigen::MatrixXd c(m + extra + 1, p.numVariables());
  c << p.C, p.C.topRows(extra), 2.0 * p.C.row(1) + 3.0 * p.C.row(3);
  Eigen::VectorXd lc(m + extra + 1), uc(m + extra + 1);
  const Eigen::VectorXd cx = planted.problem.C * planted.x_star;
  const double combo = 2.0 * cx[1] + 3.0 * cx[3];  // rows 1 and 3 are active at their lower side
  lc << p.l_c, p.l_c.head(extra), combo;           // weakly active (degenerate)
  uc << p.u_c, p.u_c.head(extra), kInf;
  p.C = c;
  p.l_c = lc;
  p.u_c = uc;
  QpSolver solver(p.numVariables(), p.numEqualities(), p.numInequalities());
  const QpResult& r = solver.solve(p);
  ASSERT_EQ(r.status, QpStatus::kSolved) << toString(r.status);
  EXPECT_LE((r.x - planted.x_star).cwiseAbs().maxCoeff(),
            1e4 * kEps * 40 * std::max(1.0, planted.x_star.cwiseAbs().maxCoeff()));
}

// An LP (H = 0: proximal-point iterations) with a closed-form vertex solution:
// min -x1 - x2  s.t.  x1 + 2 x2 <= 4,  3 x1 + x2 <= 6,  x >= 0  ->  x = (1.6, 1.2).
TEST(QpSolverSemidefinite, LinearProgramVertex) {
  QpProblem p;
  p.H = Eigen::MatrixXd::Zero(2, 2);
  p.f = Eigen::Vector2d(-1.0, -1.0);
  p.A_eq.resize(0, 2);
  p.b_eq.resize(0);
  p.C.resize(2, 2);
  p.C << 1.0, 2.0, 3.0, 1.0;
  p.l_c = Eigen::Vector2d::Constant(-kInf);
  p.u_c = Eigen::Vector2d(4.0, 6.0);
  p.l = Eigen::Vector2d::Zero();
  p.u = Eigen::Vector2d::Constant(kInf);
  QpSolver solver(2, 0, 2);
  const QpResult& r = solver.solve(p);
  ASSERT_EQ(r.status, QpStatus::kSolved);
  EXPECT_GE(r.proximal_iterations, 1);
  EXPECT_NEAR(r.x[0], 1.6, 1e-9);
  EXPECT_NEAR(r.x[1], 1.2, 1e-9);
  EXPECT_NEAR(r.objective, -2.8, 1e-9);
  // y_c = (0.4, 0.2) from -c = C' y (both rows at their upper side).
  EXPECT_NEAR(r.y_c[0], 0.4, 1e-6);
  EXPECT_NEAR(r.y_c[1], 0.2, 1e-6);
}

// An unbounded LP has no solution: never reported as solved.
TEST(QpSolverSemidefinite, UnboundedIsNotSolved) {
  QpProblem p;
  p.H = Eigen::MatrixXd::Zero(2, 2);
  p.f = Eigen::Vector2d(-1.0, 0.0);
  p.A_eq.resize(0, 2);
  p.b_eq.resize(0);
  p.C.resize(0, 2);
  p.l_c.resize(0);
  p.u_c.resize(0);
  p.l = Eigen::Vector2d::Zero();
  p.u = Eigen::Vector2d::Constant(kInf);
  QpSettings s;
  s.max_proximal_iterations = 50;
  QpSolver solver(2, 0, 0, s);
  EXPECT_NE(solver.solve(p).status, QpStatus::kSolved);
}

QpProblem boxProblem() {
  // min 1/2 ||x||^2 - 1'x, 0 <= x <= 1, one row x1 + x2 >= 0.5
  QpProblem p;
  p.H = Eigen::MatrixXd::Identity(2, 2);
  p.f = Eigen::Vector2d(-1.0, -1.0);
  p.A_eq.resize(0, 2);
  p.b_eq.resize(0);
  p.C = Eigen::RowVector2d(1.0, 1.0);
  p.l_c = Eigen::VectorXd::Constant(1, 0.5);
  p.u_c = Eigen::VectorXd::Constant(1, kInf);
  p.l = Eigen::Vector2d::Zero();
  p.u = Eigen::Vector2d::Ones();
  return p;
}

TEST(QpSolverStatus, InfeasibleRowsAndBounds) {
  QpSolver solver(2, 0, 1);
  QpProblem p = boxProblem();
  p.l_c[0] = 3.0;  // x1 + x2 >= 3 with x in [0, 1]^2: the dual step finds no blocking constraint
  const QpResult& r = solver.solve(p);
  EXPECT_EQ(r.status, QpStatus::kInfeasible);
  p = boxProblem();
  p.l[0] = 2.0;  // l > u
  EXPECT_EQ(solver.solve(p).status, QpStatus::kInfeasible);
  // x >= +inf, x <= -inf, a row >= +inf or <= -inf cannot hold (they were once ignored).
  p = boxProblem();
  p.l[0] = p.u[0] = kInf;
  EXPECT_EQ(solver.solve(p).status, QpStatus::kInfeasible);
  p = boxProblem();
  p.l[1] = p.u[1] = -kInf;
  EXPECT_EQ(solver.solve(p).status, QpStatus::kInfeasible);
  p = boxProblem();
  p.l_c[0] = p.u_c[0] = kInf;
  EXPECT_EQ(solver.solve(p).status, QpStatus::kInfeasible);
  p = boxProblem();
  p.u_c[0] = -kInf;
  p.l_c[0] = -kInf;
  EXPECT_EQ(solver.solve(p).status, QpStatus::kInfeasible);
}

// A problem rejected before the iterations reports nothing of the previous solve.
TEST(QpSolverStatus, RejectedProblemCarriesNothingOver) {
  QpSolver solver(2, 0, 1);
  QpProblem p = boxProblem();
  p.f.setZero();
  p.l_c[0] = 1.5;  // min 1/2 ||x||^2 s.t. x1 + x2 >= 1.5: the row is active at (0.75, 0.75)
  ASSERT_EQ(solver.solve(p).status, QpStatus::kSolved);
  ASSERT_GT(solver.result().working_set.size(), 0);
  p.l[0] = 2.0;  // l > u
  const QpResult& r = solver.solve(p);
  EXPECT_EQ(r.status, QpStatus::kInfeasible);
  EXPECT_EQ(r.working_set.size(), 0);
  EXPECT_EQ(r.y_c.cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(r.x.cwiseAbs().maxCoeff(), 0.0);
}

// Extreme magnitudes in C: squared row norms that overflow only when summed over rows, and an
// entry whose square underflows to 0 next to a normal one in the same row.
QpProblem unboundedBox(int n, int m) {
  QpProblem q;
  q.H = Eigen::MatrixXd::Identity(n, n);
  q.f = Eigen::VectorXd::Zero(n);
  q.A_eq.resize(0, n);
  q.b_eq.resize(0);
  q.C = Eigen::MatrixXd::Zero(m, n);
  q.l_c = Eigen::VectorXd::Constant(m, -kInf);
  q.u_c = Eigen::VectorXd::Constant(m, kInf);
  q.l = Eigen::VectorXd::Constant(n, -kInf);
  q.u = Eigen::VectorXd::Constant(n, kInf);
  return q;
}

TEST(QpSolverStatus, HugeRowEntries) {
  {  // 1.2e154 x0 >= 1.2e154: each row norm^2 = 1.44e308 is finite, their sum is not
    QpProblem q = unboundedBox(2, 2);
    q.C(0, 0) = q.C(1, 1) = 1.2e154;
    q.l_c[0] = 1.2e154;
    QpSolver solver(2, 0, 2);
    const QpResult& r = solver.solve(q);
    ASSERT_EQ(r.status, QpStatus::kSolved);
    EXPECT_NEAR(r.x[0], 1.0, 1e-12);
    EXPECT_NEAR(r.x[1], 0.0, 1e-12);
  }
}

TEST(QpSolverStatus, TinyRowEntries) {
  {  // x0 + 1e-8 x4 <= 0 written as 1e-155 x0 + 1e-163 x4 <= 0, f4 = -1000: x4 = 1000 pushes the
     // row up, so x0 = -1e-5 at the optimum. (1e-163)^2 underflows to 0: the row's block in
     // columns 4..7 must still count as nonzero.
    QpProblem q = unboundedBox(5, 1);
    q.C(0, 0) = 1e-155;
    q.C(0, 4) = 1e-163;
    q.u_c[0] = 0.0;
    q.f[4] = -1e3;
    QpSolver solver(5, 0, 1);
    const QpResult& r = solver.solve(q);
    ASSERT_EQ(r.status, QpStatus::kSolved);
    EXPECT_LE(r.x[0] + 1e-8 * r.x[4], 1e-9);
    EXPECT_NEAR(r.x[0], -1e-5, 1e-9);
  }
}

TEST(QpSolverStatus, InfeasibleEqualities) {
  // x1 + x2 = 1 and 2 x1 + 2 x2 = 3: the second is dependent and inconsistent.
  QpProblem p = boxProblem();
  p.u = Eigen::Vector2d::Constant(kInf);
  p.l = Eigen::Vector2d::Constant(-kInf);
  p.A_eq.resize(2, 2);
  p.A_eq << 1.0, 1.0, 2.0, 2.0;
  p.b_eq = Eigen::Vector2d(1.0, 3.0);
  QpSolver solver(2, 2, 1);
  EXPECT_EQ(solver.solve(p).status, QpStatus::kInfeasible);
  p.b_eq[1] = 2.0;  // consistent: solved, x1 = x2 = 0.5
  const QpResult& r = solver.solve(p);
  ASSERT_EQ(r.status, QpStatus::kSolved);
  EXPECT_NEAR(r.x[0], 0.5, 1e-12);
}

TEST(QpSolverStatus, InfeasibleRandom) {
  // A planted problem plus two rows that contradict each other: c'x >= b + 1, c'x <= b.
  for (unsigned seed = 0; seed < 5; ++seed) {
    PlantedQp planted = plantedQp(40, 2, 150, 1e6, 500 + seed);
    QpProblem& p = planted.problem;
    const int m = p.numInequalities();
    p.C.conservativeResize(m + 2, Eigen::NoChange);
    p.l_c.conservativeResize(m + 2);
    p.u_c.conservativeResize(m + 2);
    p.C.row(m) = p.C.row(m - 1) + p.C.row(m - 2);
    p.C.row(m + 1) = p.C.row(m);
    const double v = p.C.row(m).dot(planted.x_star);
    p.l_c[m] = v + 1.0;
    p.u_c[m] = kInf;
    p.l_c[m + 1] = -kInf;
    p.u_c[m + 1] = v;
    QpSolver solver(40, 2, m + 2);
    EXPECT_EQ(solver.solve(p).status, QpStatus::kInfeasible) << "seed " << seed;
  }
}

TEST(QpSolverStatus, IterationLimit) {
  const PlantedQp planted = plantedQp(50, 0, 200, 1e6, 9);
  QpSolver reference(50, 0, 200);
  const int needed = reference.solve(planted.problem).iterations;
  ASSERT_GT(needed, 3);
  QpSettings s;
  s.max_iterations = 3;
  QpSolver solver(50, 0, 200, s);
  const QpResult& r = solver.solve(planted.problem);
  EXPECT_EQ(r.status, QpStatus::kIterationLimit);
  EXPECT_LE(r.iterations, 3);
}

TEST(QpSolverStatus, InvalidInput) {
  QpSolver solver(2, 0, 1);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto expectInvalid = [&](QpProblem p, const char* what) {
    EXPECT_EQ(solver.solve(p).status, QpStatus::kInvalidInput) << what;
    EXPECT_FALSE(solver.result().x.hasNaN()) << what;
  };
  QpProblem p = boxProblem();
  p.H(1, 0) = nan;
  expectInvalid(p, "NaN in H");
  p = boxProblem();
  p.f[1] = nan;
  expectInvalid(p, "NaN in f");
  p = boxProblem();
  p.C(0, 1) = nan;
  expectInvalid(p, "NaN in C");
  p = boxProblem();
  p.l[0] = nan;
  expectInvalid(p, "NaN in l");
  p = boxProblem();
  p.u_c[0] = nan;
  expectInvalid(p, "NaN in u_c");
  p = boxProblem();
  p.H(0, 0) = kInf;
  expectInvalid(p, "Inf in H");
  p = boxProblem();
  p.H(1, 0) = -kInf;
  expectInvalid(p, "Inf below the diagonal of H");
  p = boxProblem();
  p.H(0, 0) = -1.0;
  expectInvalid(p, "indefinite H");
  // A non-finite entry anywhere in the lower triangle of a larger H is rejected (the solver finds
  // it through the failed factorisation, not a separate scan).
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j <= i; ++j) {
      for (double bad : {nan, kInf}) {
        QpSolver four(4, 0, 0);
        QpProblem q = unboundedBox(4, 0);
        q.H *= 2.0;
        q.H(3, 0) = q.H(0, 3) = 0.5;
        q.f.setOnes();
        ASSERT_EQ(four.solve(q).status, QpStatus::kSolved);
        q.H(i, j) = bad;
        EXPECT_EQ(four.solve(q).status, QpStatus::kInvalidInput)
            << "H(" << i << ", " << j << ") = " << bad;
      }
    }
  }
  p = boxProblem();
  p.f.resize(3);
  p.f.setZero();
  expectInvalid(p, "f of the wrong size");
  p = boxProblem();
  WorkingSet wrong(3, 1);
  EXPECT_EQ(solver.solve(p, wrong).status, QpStatus::kInvalidInput);
  QpSolver other(3, 0, 1);
  EXPECT_EQ(other.solve(boxProblem()).status, QpStatus::kInvalidInput);
  // and a valid solve afterwards still works: x = (1, 1) minus nothing -> (1, 1) is the box
  // corner since the unconstrained minimiser is (1, 1)
  const QpResult& r = solver.solve(boxProblem());
  ASSERT_EQ(r.status, QpStatus::kSolved);
  EXPECT_NEAR(r.x[0], 1.0, 1e-12);
}

TEST(QpSolverSettings, ValidateNamesTheField) {
  QpSettings s;
  s.primal_tolerance = -1.0;
  try {
    s.validate();
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("primal_tolerance"), std::string::npos);
  }
  s = QpSettings{};
  s.max_iterations = -1;  // 0 is the automatic cap
  EXPECT_THROW(s.validate(), std::invalid_argument);
  EXPECT_THROW(QpSolver(2, 0, 0, s), std::invalid_argument);
  EXPECT_THROW(QpSolver(0, 0, 0), std::invalid_argument);
  EXPECT_STREQ(toString(QpStatus::kIterationLimit), "iteration_limit");
  EXPECT_STREQ(toString(QpStatus::kSolved), "solved");
}

// A slowly varying sequence: H, C, f and bounds all drift a little each step.
std::vector<QpProblem> slowSequence(int steps) {
  const PlantedQp base = plantedQp(45, 0, 250, 1e6, 4242);
  std::mt19937 rng(7);
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::MatrixXd dh(45, 45), dc(250, 45);
  for (int j = 0; j < 45; ++j)
    for (int i = 0; i < 45; ++i) dh(i, j) = normal(rng);
  dh = (dh * dh.transpose()).eval() / 45.0;  // positive semidefinite drift keeps H definite
  for (int j = 0; j < 45; ++j)
    for (int i = 0; i < 250; ++i) dc(i, j) = normal(rng);
  Eigen::VectorXd df(45);
  for (int i = 0; i < 45; ++i) df[i] = normal(rng);
  std::vector<QpProblem> seq;
  for (int k = 0; k < steps; ++k) {
    QpProblem p = base.problem;
    const double t = 0.01 * k;
    p.H += t * dh;
    p.C += 0.1 * t * dc;
    p.f += t * df;
    for (int i = 0; i < 250; ++i) {
      if (std::isfinite(p.u_c[i])) p.u_c[i] += 0.2 * t;
    }
    seq.push_back(p);
  }
  return seq;
}

TEST(QpSolverWarmStart, FewerIterationsSameSolution) {
  const std::vector<QpProblem> seq = slowSequence(30);
  QpSolver cold(45, 0, 250), warm(45, 0, 250);
  int cold_total = 0, warm_total = 0;
  WorkingSet ws(45, 250);
  for (size_t k = 0; k < seq.size(); ++k) {
    const QpResult& rc = cold.solve(seq[k]);
    ASSERT_EQ(rc.status, QpStatus::kSolved);
    const QpResult& rw = k == 0 ? warm.solve(seq[k]) : warm.solve(seq[k], ws);
    ASSERT_EQ(rw.status, QpStatus::kSolved);
    ws = rw.working_set;
    if (k > 0) {
      cold_total += rc.iterations;
      warm_total += rw.iterations;
    }
    // Same unique minimiser: both are backward-stable solves with cond(H) ~ 1e6.
    const double scale = std::max(1.0, rc.x.cwiseAbs().maxCoeff());
    EXPECT_LE((rw.x - rc.x).cwiseAbs().maxCoeff(), 1e-8 * scale) << "step " << k;
  }
  std::printf("[warm] iterations over 29 steps: cold %d, warm %d\n", cold_total, warm_total);
  EXPECT_LT(warm_total, cold_total);
}

TEST(QpSolverWarmStart, SameHessianReusesFactorisation) {
  PlantedQp planted = plantedQp(40, 3, 160, 1e6, 31);
  QpProblem p = planted.problem;
  QpSettings checked;
  checked.unchanged_check = UnchangedCheck::kAlways;  // the declarations below are true
  QpSolver solver(40, 3, 160, checked), cold(40, 3, 160);
  ASSERT_EQ(solver.solve(p).status, QpStatus::kSolved);
  for (int k = 1; k <= 10; ++k) {
    p.f = planted.problem.f * (1.0 + 0.02 * k);
    p.l = planted.problem.l.array() - 0.01 * k;
    p.b_eq = planted.problem.b_eq.array() + 0.01 * k;
    const QpResult& rc = cold.solve(p);
    ASSERT_EQ(rc.status, QpStatus::kSolved);
    const WorkingSet ws = solver.result().working_set;
    // The last working set (J and R kept), none (a cold start from the stored L^-T), or a
    // different one (L^-T restored after the updates of the last solve, then the warm additions).
    WorkingSet other = ws;
    for (auto& side : other.bounds) side = ActiveSide::kInactive;
    auto first_row = std::find_if(other.rows.begin(), other.rows.end(),
                                  [](ActiveSide a) { return a != ActiveSide::kInactive; });
    if (first_row != other.rows.end()) *first_row = ActiveSide::kInactive;
    ASSERT_NE(other.size(), ws.size());
    const unsigned changed = kUpdateF | kUpdateBounds;
    const QpResult& rs = k % 3 == 0   ? solver.resolve(p, changed, &ws)
                         : k % 3 == 1 ? solver.resolve(p, changed)
                                      : solver.resolve(p, changed, &other);
    ASSERT_EQ(rs.status, QpStatus::kSolved);
    EXPECT_LE((rs.x - rc.x).cwiseAbs().maxCoeff(),
              1e-8 * std::max(1.0, rc.x.cwiseAbs().maxCoeff()));
  }
}

// The controller's own QPs of the follow-a-slower-vehicle scenario (tests/data/traffic_qps/: n =
// 43, m = 362, distance rows active), in pairs of consecutive control steps.
std::vector<QpProblem> trafficProblems() {
  std::vector<QpProblem> out;
  for (const char* step : {"0400", "0401", "0500", "0501", "0950", "0951", "1100", "1101"}) {
    out.push_back(
        readQpsFile(std::string(TRUCKMPC_TEST_DATA_DIR) + "/traffic_qps/step_" + step + ".QPS")
            .problem);
  }
  return out;
}

// Zero heap allocations in every solve path, on an MPC-sized problem.
TEST(QpSolverAllocations, SolveNeverAllocates) {
  if (!kCountingAllocations) GTEST_SKIP() << "built with TRUCKMPC_COUNT_ALLOCATIONS=OFF";
  const std::vector<QpProblem> seq = slowSequence(4);
  QpProblem nan_problem = seq[0];
  nan_problem.f[3] = std::numeric_limits<double>::quiet_NaN();
  QpProblem infeasible = seq[0];
  infeasible.l[0] = infeasible.u[0] + 1.0;
  QpSolver solver(45, 0, 250);
  WorkingSet ws(45, 250);
  // The proximal path with the unboundedness test, the checksums and the time limit.
  QpProblem lp = unboundedBox(2, 1);
  lp.H.setZero();
  lp.f = Eigen::Vector2d(-1.0, 0.5);
  lp.C << 1.0, -1.0;
  lp.u_c[0] = 1.0;
  lp.l.setZero();
  QpSettings checked;
  checked.unchanged_check = UnchangedCheck::kAlways;
  checked.time_limit_s = 10.0;
  QpSolver small(2, 0, 1, checked);
  // A traffic QP's cold solve computes the metric of every row at once, its warm solve some rows.
  const std::vector<QpProblem> traffic = trafficProblems();
  QpSolver traffic_solver(43, 0, 362);
  WorkingSet traffic_ws(43, 362);
  // A sanity check that the counter counts.
  g_allocations = 0;
  g_counting = true;
  {
    std::vector<double> probe(10);
    (void)probe;
  }
  g_counting = false;
  ASSERT_GT(g_allocations.load(), 0);
  g_allocations = 0;
  g_counting = true;
  const QpStatus s0 = solver.solve(seq[0]).status;
  ws = solver.result().working_set;
  const QpStatus s1 = solver.solve(seq[1], ws).status;
  const QpStatus s2 =
      solver.resolve(seq[1], kUpdateF | kUpdateBounds, &solver.result().working_set).status;
  const QpStatus s3 = solver.resolve(seq[1], kUpdateC).status;
  const QpStatus s4 = solver.solve(nan_problem).status;
  const QpStatus s5 = solver.solve(infeasible).status;
  const QpStatus s6 = small.solve(lp).status;
  const QpStatus s7 = small.resolve(lp, kUpdateF, &small.result().working_set).status;
  const QpStatus s8 = traffic_solver.solve(traffic[0]).status;
  traffic_ws = traffic_solver.result().working_set;
  const QpStatus s9 = traffic_solver.solve(traffic[1], traffic_ws).status;
  g_counting = false;
  EXPECT_EQ(s8, QpStatus::kSolved);
  EXPECT_EQ(s9, QpStatus::kSolved);
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_EQ(s0, QpStatus::kSolved);
  EXPECT_EQ(s1, QpStatus::kSolved);
  EXPECT_EQ(s2, QpStatus::kSolved);
  EXPECT_EQ(s3, QpStatus::kSolved);
  EXPECT_EQ(s4, QpStatus::kInvalidInput);
  EXPECT_EQ(s5, QpStatus::kInfeasible);
  EXPECT_EQ(s6, QpStatus::kUnbounded);
  EXPECT_EQ(s7, QpStatus::kUnbounded);
}

// ---- Review "The house": tests written against the code before the fixes.

// Item 1: a same-Hessian solve after one entry of C changed. min 1/2||x||^2 - x4 s.t.
// x0 + c x4 <= 0, x0 >= 0: with c = 0 the optimum is x4 = 1; with c = 1 it is x4 = 0.
QpProblem oneRowProblem() {
  QpProblem p = unboundedBox(5, 1);
  p.f[4] = -1.0;
  p.C(0, 0) = 1.0;
  p.u_c[0] = 0.0;
  p.l[0] = 0.0;
  return p;
}

// The old resolveSameHessian trusted that C was unchanged and answered x4 = 1, solved. Now the
// caller says what changed; data declared unchanged that changed is caught by the checksum.
TEST(QpSolverHouse, ChangedConstraintMatrixIsDeclaredOrCaught) {
  QpProblem p = oneRowProblem();
  QpSettings checked;
  checked.unchanged_check = UnchangedCheck::kAlways;
  QpSolver solver(5, 0, 1, checked);
  ASSERT_EQ(solver.solve(p).status, QpStatus::kSolved);
  EXPECT_NEAR(solver.result().x[4], 1.0, 1e-12);
  p.C(0, 4) = 1.0;
  const QpResult& wrong = solver.resolve(p, kUpdateF | kUpdateBounds, &solver.result().working_set);
  EXPECT_EQ(wrong.status, QpStatus::kInvalidInput);
  ASSERT_EQ(solver.solve(p).status, QpStatus::kSolved);
  EXPECT_LE(std::abs(solver.result().x[4]), 1e-12);
  // Declared: correct with and without the check, from the last working set or cold.
  QpSolver unchecked(5, 0, 1);
  for (QpSolver* s : {&solver, &unchecked}) {
    p.C(0, 4) = 0.0;
    ASSERT_EQ(s->solve(p).status, QpStatus::kSolved);
    p.C(0, 4) = 1.0;
    const QpResult& r = s->resolve(p, kUpdateC, &s->result().working_set);
    ASSERT_EQ(r.status, QpStatus::kSolved);
    EXPECT_LE(std::abs(r.x[4]), 1e-12);
  }
}

// The old resolveSameHessian kept the factorisation of H(0, 0) = 1 after it became 100: x0 = 1.
TEST(QpSolverHouse, ChangedHessianIsDeclaredOrCaught) {
  QpProblem p = boxProblem();  // min 1/2||x||^2 - 1'x on [0, 1]^2: x = (1, 1)
  p.C.setZero();
  p.l_c[0] = -kInf;
  QpSettings checked;
  checked.unchanged_check = UnchangedCheck::kAlways;
  QpSolver solver(2, 0, 1, checked), unchecked(2, 0, 1);
  ASSERT_EQ(solver.solve(p).status, QpStatus::kSolved);
  ASSERT_EQ(unchecked.solve(p).status, QpStatus::kSolved);
  p.H(0, 0) = 100.0;  // x0 = 0.01
  EXPECT_EQ(solver.resolve(p, kUpdateF).status, QpStatus::kInvalidInput);
  ASSERT_EQ(solver.solve(p).status, QpStatus::kSolved);
  p.H(0, 0) = 50.0;
  EXPECT_EQ(solver.resolve(p, kUpdateC | kUpdateF | kUpdateBounds).status, QpStatus::kInvalidInput);
  p.H(0, 0) = 100.0;
  for (QpSolver* s : {&solver, &unchecked}) {
    const QpResult& r = s->resolve(p, kUpdateH);
    ASSERT_EQ(r.status, QpStatus::kSolved);
    EXPECT_NEAR(r.x[0], 0.01, 1e-15);
  }
  // The default check is on exactly in debug builds (this file is built like the library).
  QpSolver by_default(2, 0, 1);
  ASSERT_EQ(by_default.solve(p).status, QpStatus::kSolved);
  p.H(0, 0) = 1.0;
  const QpStatus st = by_default.resolve(p, kUpdateNone).status;
#ifdef NDEBUG
  // Trusted; here the stationarity residual, computed with the true H, exposes the stale
  // factorisation (a stale C need not show: its row scales and pattern are cached too).
  EXPECT_EQ(st, QpStatus::kNumericalError);
#else
  EXPECT_EQ(st, QpStatus::kInvalidInput);
#endif
}

// Item 2: H = s (H0 + delta G), H0 positive semidefinite with a k-dimensional null space (the
// first k coordinates), G symmetric with ||G||_2 = 1: eigenvalues of H down to about -delta s.
// The planted x* has the k null-space variables at a bound of a finite box with multipliers
// >= 0.1 (so the critical cone lies in the range of H0, where H0 >= lambda0 s), n/8 rows active
// with multipliers >= 0.1, everything else inactive with a margin. For small delta, x* is the
// unique global minimiser on the (bounded) feasible set: along a feasible d the objective grows
// at least by 0.1 |d_Z|_1 - delta s |d|^2 / 2 + lambda0 s |d_rest|^2 / 2.
struct NearlySemidefinite {
  QpProblem problem;
  Eigen::VectorXd x_star;
  double lambda_min = 0.0;  ///< smallest eigenvalue of H
  double lambda0 = 0.0;     ///< smallest nonzero eigenvalue of H0 (times s)
};

NearlySemidefinite nearlySemidefinite(int n, int k, int m, double delta, double s, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  NearlySemidefinite out;
  QpProblem& p = out.problem;
  const int r = n - k;
  Eigen::MatrixXd a(r, r);
  for (int j = 0; j < r; ++j)
    for (int i = 0; i < r; ++i) a(i, j) = normal(rng);
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(a);
  const Eigen::MatrixXd v = qr.householderQ();
  Eigen::VectorXd lambda(r);
  for (int i = 0; i < r; ++i) lambda[i] = std::pow(10.0, -2.0 + 2.0 * i / double(r - 1));
  Eigen::MatrixXd h0 = Eigen::MatrixXd::Zero(n, n);
  h0.bottomRightCorner(r, r) = v * lambda.asDiagonal() * v.transpose();
  Eigen::MatrixXd g(n, n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) g(i, j) = normal(rng);
  g = (0.5 * (g + g.transpose())).eval();
  g /= Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(g).eigenvalues().cwiseAbs().maxCoeff();
  p.H = s * (h0 + delta * g);
  p.H = (0.5 * (p.H + p.H.transpose())).eval();
  out.lambda_min = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(p.H).eigenvalues()[0];
  out.lambda0 = s * lambda.minCoeff();
  out.x_star.resize(n);
  for (int i = 0; i < n; ++i) out.x_star[i] = normal(rng);
  p.A_eq.resize(0, n);
  p.b_eq.resize(0);
  p.C.resize(m, n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < m; ++i) p.C(i, j) = normal(rng);
  const Eigen::VectorXd cx = p.C * out.x_star;
  p.l_c.resize(m);
  p.u_c.resize(m);
  Eigen::VectorXd y_c = Eigen::VectorXd::Zero(m);
  for (int i = 0; i < m; ++i) {
    const double margin = 0.1 + unit(rng);
    p.l_c[i] = cx[i] - margin;
    p.u_c[i] = cx[i] + margin;
    if (i < n / 8) {  // active at the upper side
      p.u_c[i] = cx[i];
      y_c[i] = 0.1 + unit(rng);
    }
  }
  p.l.resize(n);
  p.u.resize(n);
  Eigen::VectorXd y_b = Eigen::VectorXd::Zero(n);
  for (int j = 0; j < n; ++j) {
    const double margin = 0.1 + unit(rng);
    p.l[j] = out.x_star[j] - margin;
    p.u[j] = out.x_star[j] + margin;
    if (j < k) {  // a null-space variable at one side of a finite box
      const bool upper = j % 2 == 0;
      (upper ? p.u[j] : p.l[j]) = out.x_star[j];
      y_b[j] = upper ? 0.1 + unit(rng) : -(0.1 + unit(rng));
    }
  }
  p.f = -(p.H * out.x_star + p.C.transpose() * y_c + y_b);
  return out;
}

// Eigenvalues down to -1e-7, -1e-6 and -1e-5 of max |H_ii| (published data rounded to a few
// digits): accepted as semidefinite. The old fixed rho = 1e-6 max |H_ii| rejected the last two.
TEST(QpSolverHouse, RoundingLevelIndefiniteHessianIsSolved) {
  for (unsigned seed = 0; seed < 6; ++seed) {
    const double s = 10.0 * (1 + seed);
    const double delta = std::pow(10.0, -7.0 + seed % 3);
    const NearlySemidefinite t = nearlySemidefinite(30, 8, 20, delta, s, 100 + seed);
    const QpProblem& p = t.problem;
    const double max_diag = p.H.diagonal().cwiseAbs().maxCoeff();
    ASSERT_LT(t.lambda_min, -0.3 * delta * max_diag) << "the test needs an indefinite H";
    QpSolver solver(30, 0, 20);
    const QpResult& r = solver.solve(p);
    ASSERT_EQ(r.status, QpStatus::kSolved) << toString(r.status) << " seed " << seed
                                           << " lambda_min / max_diag " << t.lambda_min / max_diag;
    // Stationarity residual at most proximal_tolerance max(1, |f|) (the stopping rule), turned
    // into a distance by the curvature lambda0 on the critical cone; 10x for the rounding.
    const double x_tol = 10.0 * 1e-10 * std::max(1.0, p.f.cwiseAbs().maxCoeff()) / t.lambda0;
    EXPECT_LE((r.x - t.x_star).cwiseAbs().maxCoeff(), x_tol) << "seed " << seed;
  }
}

TEST(QpSolverHouse, ClearlyIndefiniteHessianIsInvalid) {
  const NearlySemidefinite t = nearlySemidefinite(30, 8, 20, 1e-2, 10.0, 7);
  ASSERT_LT(t.lambda_min, -0.3e-2 * t.problem.H.diagonal().cwiseAbs().maxCoeff());
  QpSolver solver(30, 0, 20);
  EXPECT_EQ(solver.solve(t.problem).status, QpStatus::kInvalidInput);
}

// Item 2: 1100 active upper bounds need 1100 additions, more than the old fixed cap of 1000.
TEST(QpSolverHouse, IterationCapScalesWithTheProblem) {
  const int n = 1100;
  QpProblem p = unboundedBox(n, 0);
  p.f.setConstant(-2.0);
  p.u.setOnes();
  QpSolver solver(n, 0, 0);
  const QpResult& r = solver.solve(p);
  ASSERT_EQ(r.status, QpStatus::kSolved) << toString(r.status) << " after " << r.iterations;
  EXPECT_EQ(r.iterations, n);
  EXPECT_EQ((r.x.array() - 1.0).abs().maxCoeff(), 0.0);
}

// Item 3: an unbounded LP is reported as such, early, with the work counted.
TEST(QpSolverHouse, UnboundedIsDetected) {
  QpProblem p = unboundedBox(2, 1);
  p.H.setZero();
  p.f = Eigen::Vector2d(-1.0, 0.5);
  p.C << 1.0, -1.0;  // x0 - x1 <= 1: unbounded along (1, 1)
  p.u_c[0] = 1.0;
  p.l.setZero();
  QpSolver solver(2, 0, 1);
  const QpResult& r = solver.solve(p);
  EXPECT_STREQ(toString(r.status), "unbounded");
  EXPECT_LE(r.proximal_iterations, 20);
  EXPECT_GT(r.iterations, 0);
}

TEST(QpSolverHouse, FreshResultIsNotSolved) {
  EXPECT_STREQ(toString(QpResult{}.status), "not_solved");
}

// A semidefinite QP unbounded along e1 (no curvature, f decreasing, no bound that way), and an
// LP whose optimum lies far away but is finite: only the first is unbounded.
TEST(QpSolverHouse, UnboundedSemidefiniteAndFarButBounded) {
  QpProblem p = unboundedBox(3, 1);
  p.H(0, 0) = 0.0;
  p.f = Eigen::Vector3d(-1.0, 1.0, 0.0);
  p.C << 0.0, 1.0, 1.0;  // x1 + x2 >= 1
  p.l_c[0] = 1.0;
  p.l(0) = 0.0;
  QpSolver solver(3, 0, 1);
  const QpResult& r = solver.solve(p);
  EXPECT_EQ(r.status, QpStatus::kUnbounded) << toString(r.status);
  EXPECT_LE(r.proximal_iterations, 20);
  p.u(0) = 1e8;  // now bounded: x0 = 1e8
  const QpResult& b = solver.solve(p);
  ASSERT_EQ(b.status, QpStatus::kSolved) << toString(b.status);
  EXPECT_NEAR(b.x[0], 1e8, 1e-9 * 1e8);  // primal_tolerance * max(1, |bound|)
}

TEST(QpSolverHouse, TimeLimit) {
  const PlantedQp planted = plantedQp(80, 0, 400, 1e6, 11);
  QpSolver reference(80, 0, 400);
  ASSERT_GT(reference.solve(planted.problem).iterations, 16);
  QpSettings s;
  s.time_limit_s = 1e-9;
  QpSolver solver(80, 0, 400, s);
  const QpResult& r = solver.solve(planted.problem);
  EXPECT_EQ(r.status, QpStatus::kTimeLimit);
  EXPECT_LE(r.iterations, 16);  // checked every 16 iterations
  s.time_limit_s = 60.0;
  QpSolver generous(80, 0, 400, s);
  EXPECT_EQ(generous.solve(planted.problem).status, QpStatus::kSolved);
}

// The residuals of QpResult against the independent KKT residuals of the test (which are
// absolute: the solver's are scaled by row norms and magnitudes, see QpResult).
TEST(QpSolverHouse, ResidualsAndTimesAreReported) {
  for (const RandomCase& c : randomCases()) {
    const PlantedQp planted = plantedQp(c.n, c.n_eq, c.m, c.cond, c.seed);
    const QpProblem& p = planted.problem;
    QpSolver solver(c.n, c.n_eq, c.m);
    const QpResult& r = solver.solve(p);
    ASSERT_EQ(r.status, QpStatus::kSolved);
    EXPECT_LE(r.primal_residual, solver.settings().primal_tolerance);
    EXPECT_LE(r.dual_residual, solver.settings().stationarity_tolerance);
    const KktResiduals kkt = kktResiduals(p, r);
    // The same quantity up to the rounding of the two evaluations.
    EXPECT_NEAR(r.dual_residual, kkt.stationarity / kkt.stationarity_scale, 1e-13);
    EXPECT_GE(r.setup_time_us, 0.0);
    EXPECT_LE(r.setup_time_us, r.solve_time_us);
  }
  QpSolver solver(2, 0, 1);
  QpProblem p = boxProblem();
  p.l[0] = 2.0;  // infeasible bounds: nothing computed
  ASSERT_EQ(solver.solve(p).status, QpStatus::kInfeasible);
  EXPECT_EQ(solver.result().primal_residual, QpResult::kNoResidual);
  EXPECT_EQ(solver.result().dual_residual, QpResult::kNoResidual);
}

// A loose proximal stopping rule leaves a stationarity residual between the tolerance and
// inaccurate_factor times it: kSolvedInaccurate; far beyond: kNumericalError. H = diag(0, 1e-6)
// (singular): x1 converges by the factor rho / (rho + 1e-6) = 1/2 per proximal iteration.
TEST(QpSolverHouse, SolvedInaccurate) {
  QpProblem p = unboundedBox(2, 0);
  p.H(0, 0) = 0.0;
  p.H(1, 1) = 1e-6;
  p.f = Eigen::Vector2d(-1.0, -1.0);
  p.u = Eigen::Vector2d(1.0, 1e9);  // x = (1, 1e6)
  QpSettings s;
  s.proximal_tolerance = 1e-7;
  QpSolver solver(2, 0, 0, s);
  const QpResult& r = solver.solve(p);
  ASSERT_GT(r.dual_residual, s.stationarity_tolerance);
  ASSERT_LE(r.dual_residual, s.inaccurate_factor * s.stationarity_tolerance);
  EXPECT_EQ(r.status, QpStatus::kSolvedInaccurate);
  s.inaccurate_factor = 1.0;
  QpSolver strict(2, 0, 0, s);
  EXPECT_EQ(strict.solve(p).status, QpStatus::kNumericalError);
  QpSolver defaults(2, 0, 0);
  const QpResult& d = defaults.solve(p);
  EXPECT_EQ(d.status, QpStatus::kSolved);
  EXPECT_NEAR(d.x[1], 1e6, 1e-3);
}

TEST(QpSolverHouse, NewSettingsAreValidated) {
  auto rejects = [](auto change, const char* field) {
    QpSettings s;
    change(s);
    try {
      s.validate();
      ADD_FAILURE() << field << ": no exception";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  rejects([](QpSettings& s) { s.stationarity_tolerance = 0.0; }, "stationarity_tolerance");
  rejects([](QpSettings& s) { s.inaccurate_factor = 0.5; }, "inaccurate_factor");
  rejects([](QpSettings& s) { s.direction_tolerance = 1.0; }, "direction_tolerance");
  rejects([](QpSettings& s) { s.dependent_equality_tolerance = -1.0; },
          "dependent_equality_tolerance");
  rejects([](QpSettings& s) { s.proximal_rho_max = 1e-7; }, "proximal_rho_max");
  rejects([](QpSettings& s) { s.proximal_rho_max = 1.0; }, "proximal_rho_max");
  rejects([](QpSettings& s) { s.unbounded_tolerance = 0.0; }, "unbounded_tolerance");
  rejects([](QpSettings& s) { s.time_limit_s = -1.0; }, "time_limit_s");
  rejects([](QpSettings& s) { s.time_limit_s = kInf; }, "time_limit_s");
  EXPECT_EQ(QpSolver(10, 2, 30).maxIterations(), 1000);
  EXPECT_EQ(QpSolver(100, 2, 300).maxIterations(), 4020);
  QpSettings s;
  s.max_iterations = 7;
  EXPECT_EQ(QpSolver(100, 2, 300, s).maxIterations(), 7);
  for (QpStatus st : {QpStatus::kUnbounded, QpStatus::kTimeLimit, QpStatus::kSolvedInaccurate,
                      QpStatus::kNotSolved}) {
    EXPECT_STRNE(toString(st), "unknown");
  }
  EXPECT_EQ(static_cast<int>(QpStatus::kInvalidInput), 4);  // stored as numbers in run traces
}

// ---------------------------------------------------------------------------------------------
// Traffic QPs (see trafficProblems).

// Cold solves against ALGLIB's IPM and the independent KKT residuals; the second step of each
// pair warm-started from the first one's working set gives the same solution.
TEST(QpSolverTraffic, ColdAndWarmSolvesAreOptimal) {
  const std::vector<QpProblem> problems = trafficProblems();
  QpSolver solver(43, 0, 362);
  for (std::size_t i = 0; i < problems.size(); ++i) {
    const QpProblem& p = problems[i];
    const QpResult cold = solver.solve(p);
    ASSERT_EQ(cold.status, QpStatus::kSolved) << i;
    const KktResiduals k = kktResiduals(p, cold);
    EXPECT_LE(k.stationarity, 1e-9 * k.stationarity_scale) << i;
    EXPECT_LE(k.primal, 1e-8) << i;
    EXPECT_LE(k.dual, 0.0) << i;
    EXPECT_LE(k.complementarity, 1e-8 * k.stationarity_scale) << i;
    // The IPM's objective is accurate to about its tolerance (relative).
    const AlglibSolution ref = solveWithAlglib(p, 1e-10);
    ASSERT_GT(ref.termination, 0) << i;
    EXPECT_NEAR(cold.objective, ref.objective, 1e-7 * std::max(1.0, std::abs(ref.objective))) << i;
    if (i % 2 == 1) {
      const WorkingSet previous = solver.solve(problems[i - 1]).working_set;
      const QpResult& warm = solver.solve(p, previous);
      ASSERT_EQ(warm.status, QpStatus::kSolved) << i;
      EXPECT_LE((warm.x - cold.x).cwiseAbs().maxCoeff(),
                1e-8 * std::max(1.0, cold.x.cwiseAbs().maxCoeff()))
          << i;
    }
  }
}

// Regression pin (the code's own counts, not an independent reference): a cold solve picks the
// violated constraint with the largest violation in the metric of H^{-1} and makes 22-41
// active-set changes on these QPs (DAQP: 36-42 on the same scenario's QPs; the Euclidean choice
// made 67-95). The bound 45 catches a return to the old behaviour.
TEST(QpSolverTraffic, RegressionPinColdActiveSetChanges) {
  QpSolver solver(43, 0, 362);
  for (const QpProblem& p : trafficProblems()) {
    const QpResult& r = solver.solve(p);
    ASSERT_EQ(r.status, QpStatus::kSolved);
    EXPECT_LE(r.iterations, 45);
    // No equalities, H positive definite: additions - removals = the final working set.
    const int removals = (r.iterations - r.working_set.size()) / 2;
    EXPECT_LE(removals, 10);
  }
}

// A copy has its own workspace: it continues from the same cached factors and gives the same
// results as the original, which is unaffected by the copy's solves.
TEST(QpSolverTraffic, CopyIsIndependent) {
  const std::vector<QpProblem> problems = trafficProblems();
  QpSolver a(43, 0, 362);
  a.solve(problems[0]);
  QpSolver b = a;
  EXPECT_EQ(b.result().iterations, a.result().iterations);
  const Eigen::VectorXd x0 = a.result().x;
  const QpResult& rb = b.resolve(problems[0], kUpdateF | kUpdateBounds, &b.result().working_set);
  EXPECT_EQ(rb.status, QpStatus::kSolved);
  EXPECT_LE((rb.x - x0).cwiseAbs().maxCoeff(), 1e-9 * std::max(1.0, x0.cwiseAbs().maxCoeff()));
  b.solve(problems[2]);
  EXPECT_EQ(a.result().x, x0);
  QpSolver c(1, 0, 0);
  c = std::move(b);
  EXPECT_EQ(c.numInequalities(), 362);
  EXPECT_EQ(c.solve(problems[3]).status, QpStatus::kSolved);
}

}  // namespace
}  // namespace truckmpc::qp
