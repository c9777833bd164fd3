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
#include <limits>
#include <memory>
#include <vector>

namespace truckmpc::qp {

/// The outcome of a solve. The integer values are stable (run traces store them as numbers): new
/// statuses are appended.
enum class QpStatus {
  kSolved = 0,          ///< converged; primal and dual residuals within their tolerances
  kInfeasible = 1,      ///< the constraints are proven inconsistent (also l > u); x is no solution
  kIterationLimit = 2,  ///< the iteration cap (QpSolver::maxIterations()) or
                        ///< max_proximal_iterations reached
  kNumericalError = 3,  ///< a factorisation broke down, a non-finite value appeared, or the final
                        ///< residuals exceed inaccurate_factor times their tolerances
  kInvalidInput = 4,    ///< dimension mismatch, NaN (or Inf) in the data, H clearly indefinite, or
                        ///< data declared unchanged (QpSolver::resolve) that changed
  kUnbounded = 5,       ///< dual infeasible: the objective decreases without bound along a
                        ///< feasible direction d with H d = 0, f'd < 0 (semidefinite H only)
  kTimeLimit = 6,       ///< QpSettings::time_limit_s reached; x is the last iterate
  kSolvedInaccurate = 7,  ///< converged, but a residual is above its tolerance (within
                          ///< inaccurate_factor times it)
  kNotSolved = 8,         ///< a fresh QpResult: no solve has written it
};

/// "solved", "infeasible", "iteration_limit", "numerical_error", "invalid_input", "unbounded",
/// "time_limit", "solved_inaccurate", "not_solved".
const char* toString(QpStatus status) noexcept;

/// What changed since the last solve, for QpSolver::resolve (a bit mask, as DAQP's update_ldp).
/// The solver caches the factorisation of H, the row scales and sparsity pattern of A_eq and C,
/// and the factorisation of the working set; a flag that is not set promises that the data
/// behind it is bit-for-bit unchanged.
enum QpUpdate : unsigned {
  kUpdateNone = 0,
  kUpdateH = 1,       ///< H changed: refactorise H
  kUpdateC = 2,       ///< A_eq or C changed: rescale the rows, rebuild the working-set factors
  kUpdateBounds = 4,  ///< b_eq, l_c, u_c, l or u changed (re-read on every solve: O(n + m))
  kUpdateF = 8,       ///< f changed (re-read on every solve)
  kUpdateAll = kUpdateH | kUpdateC | kUpdateBounds | kUpdateF,
};

/// Whether QpSolver::resolve verifies that the data its mask declares unchanged is unchanged (a
/// checksum of the lower triangle of H and of A_eq, C; O(n^2 + n m) per solve).
enum class UnchangedCheck : std::uint8_t {
  kDebugBuilds,  ///< checked when the library is built without NDEBUG
  kAlways,
  kNever,
};

/// Solver settings. Every tolerance is dimensionless: rows of A_eq and C are scaled internally to
/// unit Euclidean norm, so a row tolerance applies to (c_i'x - bound) / ||c_i||.
struct QpSettings {
  /// A (scaled) constraint counts as violated when it is violated by more than
  /// primal_tolerance * max(1, |bound|); kSolved needs primal_residual <= primal_tolerance.
  /// Must be > 0.
  double primal_tolerance = 1e-9;
  /// A multiplier of a warm-start constraint counts as negative (and the constraint is dropped)
  /// below -dual_tolerance * max(1, max |u|). Must be > 0.
  double dual_tolerance = 1e-9;
  /// kSolved needs dual_residual (the relative stationarity residual, see QpResult) <=
  /// stationarity_tolerance. Must be > 0.
  double stationarity_tolerance = 1e-9;
  /// A converged solve whose residuals exceed their tolerances but not inaccurate_factor times
  /// them is kSolvedInaccurate (beyond that: kNumericalError). Must be >= 1.
  double inaccurate_factor = 1e3;
  /// Cap on iterations (active-set changes, plus one per proximal-point iteration), over all
  /// proximal iterations of one solve. 0 (the default) means max(1000, 10 (n + n_eq + n_ineq)):
  /// a cold start adds each active constraint once, and drops are rarer than additions.
  /// Must be >= 0.
  int max_iterations = 0;
  /// A constraint whose normal, projected on the null space of the active set (in the H-metric),
  /// is shorter than this (relative to its full length) is treated as linearly dependent on the
  /// active set. Must be in (0, 1).
  double linear_dependence_tolerance = 1e-10;
  /// An entry r_k of the dual step direction counts as positive above direction_tolerance *
  /// max(1, ||r||_inf): a few hundred rounding errors of the back substitution. Must be in (0, 1).
  double direction_tolerance = 1e-12;
  /// An equality skipped as linearly dependent on earlier ones must hold at x to
  /// dependent_equality_tolerance * max(1, |b|) (scaled row), else the problem is infeasible: its
  /// residual is the rounding of the equalities it depends on, so this is looser than
  /// primal_tolerance. Must be > 0.
  double dependent_equality_tolerance = 1e-6;
  /// H is treated as singular (positive semidefinite) when a Cholesky pivot is at most
  /// singular_tolerance * max(1, max_i H_ii); the solver then uses proximal-point iterations.
  /// Must be in (0, 1).
  double singular_tolerance = 1e-12;
  /// Initial proximal weight rho of the proximal-point iterations, relative to
  /// max(1, max_i |H_ii|). Must be > 0.
  double proximal_rho = 1e-6;
  /// When H + rho I cannot be factorised, rho is increased tenfold up to proximal_rho_max
  /// (relative to max(1, max_i |H_ii|)): H whose eigenvalues are above about -proximal_rho_max
  /// max_i |H_ii| is accepted (indefinite at the level of the rounding of its data), a more
  /// negative eigenvalue is kInvalidInput. Must be >= proximal_rho and < 1.
  double proximal_rho_max = 1e-4;
  /// The proximal iterations stop when rho ||x_{k+1} - x_k||_inf <= proximal_tolerance *
  /// max(1, ||f||_inf): x_{k+1} solves exactly the QP whose f is perturbed by
  /// rho (x_{k+1} - x_k). Must be > 0.
  double proximal_tolerance = 1e-10;
  /// Cap on proximal-point iterations. Must be >= 1.
  int max_proximal_iterations = 2000;
  /// A proximal step d = x_{k+1} - x_k proves the problem unbounded (kUnbounded) when, relative
  /// to ||d||_inf, ||H d||_inf <= tol max(1, max_i |H_ii|), f'd < -tol max(1, ||f||_inf), and d
  /// is a recession direction of the constraints to tol (scaled rows: |a_i'd| <= tol for
  /// equalities, c_i'd >= -tol for a finite lower side, <= tol for a finite upper side, the
  /// same for bounds). Must be in (0, 1).
  double unbounded_tolerance = 1e-9;
  /// Wall-clock budget of one solve [s], checked every 16 iterations and every proximal
  /// iteration (steady clock); 0 means none. Must be >= 0.
  double time_limit_s = 0.0;
  /// Bound values with |v| >= infinity are treated as infinite (no constraint). Must be > 0.
  double infinity = 1e20;
  /// See UnchangedCheck.
  UnchangedCheck unchanged_check = UnchangedCheck::kDebugBuilds;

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
  QpStatus status = QpStatus::kNotSolved;
  Eigen::VectorXd x;         ///< the primal solution (meaningful when status is kSolved or
                             ///< kSolvedInaccurate; the last iterate at an iteration/time limit)
  Eigen::VectorXd y_eq;      ///< equality multipliers, n_eq
  Eigen::VectorXd y_c;       ///< row multipliers, n_ineq
  Eigen::VectorXd y_bounds;  ///< bound multipliers, n
  double objective = 0.0;    ///< 1/2 x'Hx + f'x + objective_constant at x
  /// Largest violation of any equality, row or bound at x, each row scaled to unit norm and the
  /// violation divided by max(1, |bound|) (the units of primal_tolerance); +inf when no x was
  /// computed (invalid input, infeasible bounds).
  double primal_residual = kNoResidual;
  /// ||H x + f + A_eq'y_eq + C'y_c + y_bounds||_inf / max(1, ||H x||_inf, ||f||_inf,
  /// ||A_eq'y_eq + C'y_c + y_bounds||_inf) (the units of stationarity_tolerance); +inf when no x
  /// was computed.
  double dual_residual = kNoResidual;
  int iterations = 0;  ///< active-set changes (additions + removals) plus one per proximal-point
                       ///< iteration: what QpSolver::maxIterations() caps
  int proximal_iterations = 0;  ///< proximal-point iterations (0 when H is positive definite)
  double setup_time_us = 0.0;   ///< wall-clock time of the checks, row scaling, factorisation of
                                ///< H and bound preparation, part of solve_time_us [us]
  double solve_time_us = 0.0;   ///< wall-clock time of the whole solve call [us]
  WorkingSet working_set;       ///< the final working set, for a warm start of the next solve

  static constexpr double kNoResidual = std::numeric_limits<double>::infinity();
};

/// The workspace and solver: sized once from the dimensions; solve() never allocates.
class QpSolver {
 public:
  /// Allocates everything for problems of n variables, n_eq equalities and n_ineq rows. Throws
  /// std::invalid_argument on negative dimensions or invalid settings.
  QpSolver(int n, int n_eq, int n_ineq, const QpSettings& settings = {});
  ~QpSolver();
  /// A copy holds its own workspace (of the same dimensions and settings, with the same cached
  /// factors and last result); copying allocates.
  QpSolver(const QpSolver& other);
  QpSolver& operator=(const QpSolver& other);
  /// A moved-from solver may only be destroyed or assigned to.
  QpSolver(QpSolver&& other) noexcept;
  QpSolver& operator=(QpSolver&& other) noexcept;

  /// Cold start on new data (everything changed). Never allocates, never throws, never reports a
  /// non-finite x as solved.
  const QpResult& solve(const QpProblem& problem) noexcept;
  /// Warm start on new data from a previous working set (e.g. result().working_set of the last
  /// step): its constraints are added first (linearly dependent ones skipped, ones with a
  /// negative multiplier dropped), then the dual iterations continue as usual.
  const QpResult& solve(const QpProblem& problem, const WorkingSet& warm) noexcept;
  /// A solve that reuses what `changed` (QpUpdate flags) does not invalidate: without kUpdateH
  /// the factorisation of H; without kUpdateC the row scales of A_eq and C; without both, and
  /// with warm equal to the last working set (e.g. &result().working_set), the factorisation of
  /// the working set as well (a step then costs O(n^2) + the violation checks). warm = nullptr is
  /// a cold start. With the check of QpSettings::unchanged_check, data declared unchanged that
  /// changed is kInvalidInput; without it, it is the caller's promise. The first solve, and any
  /// solve after a rejected one, refactorises whatever `changed` says.
  const QpResult& resolve(const QpProblem& problem, unsigned changed,
                          const WorkingSet* warm = nullptr) noexcept;

  /// The iteration cap in effect: QpSettings::max_iterations, or its automatic value.
  int maxIterations() const noexcept;
  /// The result of the last solve.
  const QpResult& result() const noexcept;
  const QpSettings& settings() const noexcept;

  int numVariables() const;
  int numEqualities() const;
  int numInequalities() const;

 private:
  struct Workspace;  // src/qp/detail/qp_workspace.hpp
  std::unique_ptr<Workspace> w_;
};

}  // namespace truckmpc::qp
