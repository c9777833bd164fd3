// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#pragma once

// A dense, convex QP solver for small MPC problems: the dual active-set method of
// D. Goldfarb and A. Idnani, "A numerically stable dual method for solving strictly convex
// quadratic programs", Mathematical Programming 27 (1983) 1-33, with the Cholesky/QR-based
// updates of M. J. D. Powell ("On the quadratic programming algorithm of Goldfarb and Idnani",
// Mathematical Programming Study 25, 1985): J = L^{-T} Q, upper-triangular R, Givens rotations on
// adding and dropping a constraint. Variable bounds are handled as bounds (a unit-vector normal),
// a two-sided row as one row with an active side, equalities are always active. A positive
// semidefinite H is handled by proximal-point iterations (solve with H + rho I and f - rho x_k,
// warm-started, until x converges), as in D. Arnstroem, A. Bemporad, D. Axehill, "A dual
// active-set solver for embedded quadratic programming using recursive LDL^T updates", IEEE TAC
// 67(8), 2022 (DAQP). See docs/qp_solver.md.

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace truckmpc::qp {

/// The outcome of a solve.
enum class QpStatus {
  kSolved,          ///< x is optimal to the tolerances of QpSettings
  kInfeasible,      ///< the constraints are proven inconsistent (also l > u); x is not a solution
  kIterationLimit,  ///< QpSettings::max_iterations (or max_proximal_iterations) reached
  kNumericalError,  ///< a factorisation broke down or a non-finite value appeared
  kInvalidInput,  ///< dimension mismatch, NaN (or Inf) in the data, or H not positive semidefinite
};

/// "solved", "infeasible", "iteration_limit", "numerical_error", "invalid_input".
const char* toString(QpStatus status) noexcept;

/// Solver settings. Every tolerance is dimensionless: rows of A_eq and C are scaled internally to
/// unit Euclidean norm, so a row tolerance applies to (c_i'x - bound) / ||c_i||.
struct QpSettings {
  /// A (scaled) constraint counts as violated when it is violated by more than
  /// primal_tolerance * max(1, |bound|). Must be > 0.
  double primal_tolerance = 1e-9;
  /// A multiplier of a warm-start constraint counts as negative (and the constraint is dropped)
  /// below -dual_tolerance; a dual step direction entry counts as positive above it. Must be > 0.
  double dual_tolerance = 1e-9;
  /// Cap on active-set changes (each addition or removal of a constraint is one iteration), over
  /// all proximal iterations of one solve. Must be >= 1.
  int max_iterations = 1000;
  /// A constraint whose normal, projected on the null space of the active set (in the H-metric),
  /// is shorter than this (relative to its full length) is treated as linearly dependent on the
  /// active set. Must be in (0, 1).
  double linear_dependence_tolerance = 1e-10;
  /// H is treated as singular (positive semidefinite) when a Cholesky pivot is at most
  /// singular_tolerance * max(1, max_i H_ii); the solver then uses proximal-point iterations.
  /// Must be in (0, 1).
  double singular_tolerance = 1e-12;
  /// Proximal weight rho of the proximal-point iterations, relative to max(1, max_i |H_ii|).
  /// Must be > 0.
  double proximal_rho = 1e-6;
  /// The proximal iterations stop when rho ||x_{k+1} - x_k||_inf <= proximal_tolerance *
  /// max(1, ||f||_inf): x_{k+1} solves exactly the QP whose f is perturbed by
  /// rho (x_{k+1} - x_k). Must be > 0.
  double proximal_tolerance = 1e-10;
  /// Cap on proximal-point iterations. Must be >= 1.
  int max_proximal_iterations = 2000;
  /// Bound values with |v| >= infinity are treated as infinite (no constraint). Must be > 0.
  double infinity = 1e20;

  /// Throws std::invalid_argument naming the field, its value and what is allowed.
  void validate() const;
};

/// The QP
///   min 1/2 x'Hx + f'x + objective_constant
///   s.t. A_eq x = b_eq,  l_c <= C x <= u_c,  l <= x <= u
/// with H symmetric positive semidefinite (n x n), A_eq (n_eq x n), C (n_ineq x n). Entries of
/// l_c, u_c, l, u may be +-infinity: a lower bound <= -QpSettings::infinity or an upper bound
/// >= +QpSettings::infinity is no bound; a lower bound of +inf or an upper bound of -inf is
/// infeasible. Only the lower triangle of H is read.
struct QpProblem {
  Eigen::MatrixXd H;                ///< Hessian, n x n
  Eigen::VectorXd f;                ///< linear cost, n
  Eigen::MatrixXd A_eq;             ///< equality rows, n_eq x n
  Eigen::VectorXd b_eq;             ///< equality right-hand side, n_eq
  Eigen::MatrixXd C;                ///< two-sided inequality rows, n_ineq x n
  Eigen::VectorXd l_c, u_c;         ///< row bounds, n_ineq each
  Eigen::VectorXd l, u;             ///< variable bounds, n each
  double objective_constant = 0.0;  ///< added to the reported objective

  int numVariables() const { return static_cast<int>(H.rows()); }
  int numEqualities() const { return static_cast<int>(A_eq.rows()); }
  int numInequalities() const { return static_cast<int>(C.rows()); }
};

/// Which side of a row or bound is in the working set.
enum class ActiveSide : std::int8_t {
  kInactive = 0,
  kLower = 1,  ///< c_i'x = l_c(i) (resp. x_j = l(j))
  kUpper = 2,  ///< c_i'x = u_c(i) (resp. x_j = u(j))
};

/// The inequalities (rows of C and variable bounds) in a working set, with their active side.
/// Equalities are always active and not listed. Sized at setup; copying one of the same size does
/// not allocate.
struct WorkingSet {
  std::vector<ActiveSide> rows;    ///< n_ineq entries, one per row of C
  std::vector<ActiveSide> bounds;  ///< n entries, one per variable

  WorkingSet() = default;
  WorkingSet(int n, int n_ineq)
      : rows(n_ineq, ActiveSide::kInactive), bounds(n, ActiveSide::kInactive) {}
  /// Marks every row and bound inactive.
  void clear();
  /// The number of active rows and bounds.
  int size() const;
};

/// The result of a solve. Multipliers follow the convention of OSQP and DAQP:
///   H x + f + A_eq' y_eq + C' y_c + y_bounds = 0,
/// with y_c(i) >= 0 when the upper side u_c(i) is active, <= 0 when the lower side is active, 0
/// when inactive (the same for y_bounds); y_eq is free.
struct QpResult {
  QpStatus status = QpStatus::kInvalidInput;
  Eigen::VectorXd x;            ///< the primal solution (meaningful only when status is kSolved)
  Eigen::VectorXd y_eq;         ///< equality multipliers, n_eq
  Eigen::VectorXd y_c;          ///< row multipliers, n_ineq
  Eigen::VectorXd y_bounds;     ///< bound multipliers, n
  double objective = 0.0;       ///< 1/2 x'Hx + f'x + objective_constant at x
  int iterations = 0;           ///< active-set changes (additions + removals), all proximal steps
  int proximal_iterations = 0;  ///< proximal-point iterations (0 when H is positive definite)
  double solve_time_us = 0.0;   ///< wall-clock time of the solve call [us]
  WorkingSet working_set;       ///< the final working set, for a warm start of the next solve
};

/// The workspace and solver: sized once from the dimensions; solve() never allocates.
class QpSolver {
 public:
  /// Allocates everything for problems of n variables, n_eq equalities and n_ineq rows. Throws
  /// std::invalid_argument on negative dimensions or invalid settings.
  QpSolver(int n, int n_eq, int n_ineq, const QpSettings& settings = {});

  /// Cold start. Never allocates, never throws, never reports a non-finite x as solved.
  const QpResult& solve(const QpProblem& problem) noexcept;
  /// Warm start from a previous working set (e.g. result().working_set of the last step): its
  /// constraints are added first (linearly dependent ones skipped, ones with a negative
  /// multiplier dropped), then the dual iterations continue as usual.
  const QpResult& solve(const QpProblem& problem, const WorkingSet& warm) noexcept;
  /// When H, A_eq and C are unchanged since the last solve (only f, b_eq, l_c, u_c, l, u changed):
  /// reuses the factorisation of H (and, when warm equals the last working set, the factorisation
  /// of the working set as well). Falls back to solve() when there is no factorisation to reuse.
  const QpResult& resolveSameHessian(const QpProblem& problem,
                                     const WorkingSet* warm = nullptr) noexcept;

  /// The result of the last solve.
  const QpResult& result() const noexcept { return result_; }
  const QpSettings& settings() const noexcept { return settings_; }

  int numVariables() const { return n_; }
  int numEqualities() const { return n_eq_; }
  int numInequalities() const { return n_ineq_; }

 private:
  const QpResult& run(const QpProblem& problem, const WorkingSet* warm, bool reuse) noexcept;
  bool dimensionsMatch(const QpProblem& problem) const noexcept;
  bool scaleRows(const QpProblem& problem) noexcept;
  bool factorHessian(const QpProblem& problem) noexcept;
  QpStatus prepareBounds(const QpProblem& problem) noexcept;
  void resetFactorisation() noexcept;
  void computeD(int id, int side) noexcept;
  void addColumn(int id, int side, double multiplier) noexcept;
  void dropPosition(int position) noexcept;
  double rhsOf(int id, int side) const noexcept;
  void recomputePrimalDual() noexcept;
  int makeDualFeasible() noexcept;
  QpStatus dualIterations(int& iterations) noexcept;
  bool sameWorkingSet(const WorkingSet& warm) const noexcept;
  int firstNonzeroOfRow(const QpProblem& p, int i) const noexcept;
  bool equalitiesConsistent() const noexcept;
  void finish(QpStatus status, const QpProblem& problem) noexcept;
  void finishWithoutSolve(QpStatus status) noexcept;

  int n_, n_eq_, n_ineq_;
  QpSettings settings_;
  QpResult result_;

  const QpProblem* problem_ = nullptr;  // the problem being solved (valid during a solve only)
  bool proximal_ = false;               // H singular: proximal-point iterations on H + rho I
  double rho_ = 0.0;
  bool factor_valid_ = false;  // L_ holds the factorisation of the last H, scales of A_eq, C
  bool j_is_inverse_ = false;  // J_ equals L^{-T} (no constraint added or dropped since)
  bool active_valid_ = false;  // J_, R_ and the active list belong together

  // Constraint ids: [0, n_eq) equalities, [n_eq, n_eq + n_ineq) rows of C, then bounds.
  Eigen::MatrixXd L_;  // Cholesky factor of H (+ rho I), lower triangle
  Eigen::MatrixXd J_;  // L^{-T} Q (= L^{-T}, upper triangular, right after the factorisation)
  Eigen::MatrixXd R_;  // upper triangular, leading q x q block used
  Eigen::VectorXd x_, f_eff_, d_, z_, r_, u_, w_, np_, cx_, x_prev_;
  Eigen::VectorXd row_scale_, eq_scale_;  // 1 / ||row||, 0 for a zero row
  Eigen::VectorXd lo_, hi_;               // scaled row bounds then variable bounds (+-inf if none)
  Eigen::VectorXd lo_tol_, hi_tol_;       // the same, widened by the primal tolerance
  Eigen::VectorXd inactive_;              // 1 for an inactive row or bound, 0 for an active one
  Eigen::VectorXd score_;                 // violation of each row and bound in the last scan
  Eigen::VectorXd ones_;                  // n ones: the "row scale" of the bounds
  struct WarmEntry {
    int first = 0;  // index of the first nonzero of the normal
    int id = 0;
    int side = 0;
  };
  std::vector<std::uint8_t> c_pattern_;   // nonzero blocks of C (see sumSquaresOfRows)
  std::vector<WarmEntry> warm_order_;     // the warm-start constraints in the order of addition
  static constexpr int kMaxRuns = 8;      // runs of nonzeros of a row handled sparsely
  std::vector<int> run_start_, run_len_;  // the runs of the current row normal
  std::vector<int> active_id_;            // constraint id of each active position
  std::vector<std::int8_t> active_side_;  // +1 lower (or equality), -1 upper
  std::vector<std::int8_t> state_;        // per constraint id: 0 inactive, +1/-1 active side
  int q_ = 0;                             // number of active constraints
  int q_eq_ = 0;                          // of which equalities (the leading positions)
};

}  // namespace truckmpc::qp
