// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// The dual active-set method of Goldfarb & Idnani (1983) in the form of Powell (1985): with
// H = L L', J = L^{-T} Q and J' N = [R; 0] for the active normals N, the minimiser of the QP on
// the active set is x = J1 R^{-T} b - J2 J2' f, and adding or dropping a constraint is a
// sequence of Givens rotations on J and R. See docs/qp_solver.md.
#include "truckmpc/qp/qp_solver.hpp"

#include "qp/detail/qp_kernels.hpp"
#include "qp/detail/qp_workspace.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>

namespace truckmpc::qp {

using detail::choleskyKernel;
using detail::gemvBlockSparse;
using detail::gemvColumnMajor;
using detail::gemvSparseX;
using detail::gemvTransposed;
using detail::gemvTransposedRuns;
using detail::inverseRootsOrZero;
using detail::inverseTransposeKernel;
using detail::kRowBlock;
using detail::maxProduct;
using detail::numColumnGroups;
using detail::numRowBlocks;
using detail::rankOneUpdate;
using detail::rawViolation;
using detail::relativeViolation;
using detail::rotatePair;
using detail::rowSquaresOfProduct;
using detail::scaledBounds;
using detail::sumSquaresOfRows;
using detail::upperSolve;
using detail::violationScores;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

void requirePositive(const char* name, double value) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw std::invalid_argument(std::string("QpSettings.") + name + " = " + std::to_string(value) +
                                ": must be a finite number > 0");
  }
}

void requireOpenUnit(const char* name, double value) {
  if (!(value > 0.0 && value < 1.0)) {
    throw std::invalid_argument(std::string("QpSettings.") + name + " = " + std::to_string(value) +
                                ": must be in (0, 1)");
  }
}

void requireAtLeast(const char* name, double value, double least, const char* what) {
  if (!(value >= least) || !std::isfinite(value)) {
    throw std::invalid_argument(std::string("QpSettings.") + name + " = " + std::to_string(value) +
                                ": must be a finite number >= " + what);
  }
}

void requireAtLeastOne(const char* name, int value) {
  if (value < 1) {
    throw std::invalid_argument(std::string("QpSettings.") + name + " = " + std::to_string(value) +
                                ": must be >= 1");
  }
}

// A checksum of the bit patterns of a column-major matrix (its lower triangle when `lower`):
// sum_k bits(a_k) (2k + 1) mod 2^64. A change of one entry changes it (2k + 1 is odd, hence
// invertible mod 2^64); -0 and +0 count as equal.
std::uint64_t checksum(const double* a, int rows, int cols, bool lower) noexcept {
  std::uint64_t sum = 0, k = 0;
  for (int j = 0; j < cols; ++j) {
    const double* col = a + static_cast<std::ptrdiff_t>(j) * rows;
    for (int i = lower ? j : 0; i < rows; ++i, ++k) {
      const double v = col[i] + 0.0;
      std::uint64_t bits = 0;
      std::memcpy(&bits, &v, sizeof bits);
      sum += bits * (2 * k + 1);
    }
  }
  return sum;
}

// Without an early exit, so that the loops vectorise: x * 0 is NaN exactly for NaN and +-Inf.
bool allFinite(const Eigen::VectorXd& v) noexcept {
  double zero = 0.0;
  for (Eigen::Index i = 0; i < v.size(); ++i) zero += v[i] * 0.0;
  return zero == 0.0;
}

bool noNaN(const Eigen::VectorXd& v) noexcept {
  int nan = 0;
  for (Eigen::Index i = 0; i < v.size(); ++i) nan |= static_cast<int>(v[i] != v[i]);
  return nan == 0;
}

}  // namespace

const char* toString(QpStatus status) noexcept {
  switch (status) {
    case QpStatus::kSolved:
      return "solved";
    case QpStatus::kInfeasible:
      return "infeasible";
    case QpStatus::kIterationLimit:
      return "iteration_limit";
    case QpStatus::kNumericalError:
      return "numerical_error";
    case QpStatus::kInvalidInput:
      return "invalid_input";
    case QpStatus::kUnbounded:
      return "unbounded";
    case QpStatus::kTimeLimit:
      return "time_limit";
    case QpStatus::kSolvedInaccurate:
      return "solved_inaccurate";
    case QpStatus::kNotSolved:
      return "not_solved";
  }
  return "unknown";
}

void QpSettings::validate() const {
  requirePositive("primal_tolerance", primal_tolerance);
  requirePositive("dual_tolerance", dual_tolerance);
  requirePositive("stationarity_tolerance", stationarity_tolerance);
  requireAtLeast("inaccurate_factor", inaccurate_factor, 1.0, "1");
  if (max_iterations < 0) {
    throw std::invalid_argument("QpSettings.max_iterations = " + std::to_string(max_iterations) +
                                ": must be >= 0 (0: automatic)");
  }
  requireOpenUnit("linear_dependence_tolerance", linear_dependence_tolerance);
  requireOpenUnit("direction_tolerance", direction_tolerance);
  requirePositive("dependent_equality_tolerance", dependent_equality_tolerance);
  requireOpenUnit("singular_tolerance", singular_tolerance);
  requirePositive("proximal_rho", proximal_rho);
  requireAtLeast("proximal_rho_max", proximal_rho_max, proximal_rho, "proximal_rho");
  if (!(proximal_rho_max < 1.0)) {
    throw std::invalid_argument(
        "QpSettings.proximal_rho_max = " + std::to_string(proximal_rho_max) + ": must be < 1");
  }
  requirePositive("proximal_tolerance", proximal_tolerance);
  requireAtLeastOne("max_proximal_iterations", max_proximal_iterations);
  requireOpenUnit("unbounded_tolerance", unbounded_tolerance);
  requireAtLeast("time_limit_s", time_limit_s, 0.0, "0 (0: none)");
  requirePositive("infinity", infinity);
}

void WorkingSet::clear() {
  std::fill(rows.begin(), rows.end(), ActiveSide::kInactive);
  std::fill(bounds.begin(), bounds.end(), ActiveSide::kInactive);
}

int WorkingSet::size() const {
  int count = 0;
  for (ActiveSide s : rows) count += s != ActiveSide::kInactive ? 1 : 0;
  for (ActiveSide s : bounds) count += s != ActiveSide::kInactive ? 1 : 0;
  return count;
}

QpSolver::Workspace::Workspace(int n, int n_eq, int n_ineq, const QpSettings& settings)
    : n_(n), n_eq_(n_eq), n_ineq_(n_ineq), settings_(settings) {
  if (n < 1 || n_eq < 0 || n_ineq < 0) {
    throw std::invalid_argument(
        "QpSolver: dimensions n = " + std::to_string(n) + ", n_eq = " + std::to_string(n_eq) +
        ", n_ineq = " + std::to_string(n_ineq) + ": need n >= 1, n_eq >= 0, n_ineq >= 0");
  }
  settings_.validate();
  max_iterations_ = settings_.max_iterations > 0 ? settings_.max_iterations
                                                 : std::max(1000, 10 * (n + n_eq + n_ineq));
#ifdef NDEBUG
  check_unchanged_ = settings_.unchanged_check == UnchangedCheck::kAlways;
#else
  check_unchanged_ = settings_.unchanged_check != UnchangedCheck::kNever;
#endif
  L_.setZero(n, n);
  J_.setZero(n, n);
  R_.setZero(n, n);
  for (Eigen::VectorXd* v : {&x_, &f_eff_, &d_, &z_, &r_, &u_, &w_, &np_, &x_prev_}) v->setZero(n);
  cx_.setZero(n_ineq);
  row_scale_.setZero(n_ineq);
  eq_scale_.setZero(n_eq);
  lo_.setZero(n_ineq + n);
  hi_.setZero(n_ineq + n);
  lo_tol_.setZero(n_ineq + n);
  hi_tol_.setZero(n_ineq + n);
  inactive_.setOnes(n_ineq + n);
  score_.setZero(n_ineq + n);
  metric_inv_.setConstant(n_ineq + n, kInf);
  metric_y_.setZero(n);
  metric_rows_.setZero(n_ineq);
  ones_.setOnes(n);
  warm_order_.assign(static_cast<std::size_t>(n + n_ineq), WarmEntry{});
  c_pattern_.assign(static_cast<std::size_t>(numColumnGroups(n)) * numRowBlocks(n_ineq), 1);
  run_start_.assign(kMaxRuns, 0);
  run_len_.assign(kMaxRuns, 0);
  active_id_.assign(n, -1);
  active_side_.assign(n, 0);
  state_.assign(n_eq + n_ineq + n, 0);
  result_.x.setZero(n);
  result_.y_eq.setZero(n_eq);
  result_.y_c.setZero(n_ineq);
  result_.y_bounds.setZero(n);
  result_.working_set = WorkingSet(n, n_ineq);
}

QpSolver::QpSolver(int n, int n_eq, int n_ineq, const QpSettings& settings)
    : w_(std::make_unique<Workspace>(n, n_eq, n_ineq, settings)) {}
QpSolver::~QpSolver() = default;
QpSolver::QpSolver(const QpSolver& other) : w_(std::make_unique<Workspace>(*other.w_)) {}
QpSolver& QpSolver::operator=(const QpSolver& other) {
  if (this != &other) w_ = std::make_unique<Workspace>(*other.w_);
  return *this;
}
QpSolver::QpSolver(QpSolver&& other) noexcept = default;
QpSolver& QpSolver::operator=(QpSolver&& other) noexcept = default;

int QpSolver::maxIterations() const noexcept {
  return w_->max_iterations_;
}
const QpResult& QpSolver::result() const noexcept {
  return w_->result_;
}
const QpSettings& QpSolver::settings() const noexcept {
  return w_->settings_;
}
int QpSolver::numVariables() const {
  return w_->n_;
}
int QpSolver::numEqualities() const {
  return w_->n_eq_;
}
int QpSolver::numInequalities() const {
  return w_->n_ineq_;
}

const QpResult& QpSolver::solve(const QpProblem& problem) noexcept {
  return w_->run(problem, nullptr, kUpdateAll);
}

const QpResult& QpSolver::solve(const QpProblem& problem, const WorkingSet& warm) noexcept {
  return w_->run(problem, &warm, kUpdateAll);
}

const QpResult& QpSolver::resolve(const QpProblem& problem, unsigned changed,
                                  const WorkingSet* warm) noexcept {
  return w_->run(problem, warm, changed);
}

// Whether the data that `changed` declares unchanged differs from the data of the cached
// factors (by checksum).
bool QpSolver::Workspace::dataChanged(const QpProblem& p, unsigned changed) const noexcept {
  if ((changed & kUpdateH) == 0 && checksum(p.H.data(), n_, n_, true) != h_checksum_) return true;
  if ((changed & kUpdateC) == 0) {
    const std::uint64_t c =
        checksum(p.C.data(), n_ineq_, n_, false) + 3 * checksum(p.A_eq.data(), n_eq_, n_, false);
    if (c != c_checksum_) return true;
  }
  return false;
}

void QpSolver::Workspace::storeChecksums(const QpProblem& p) noexcept {
  h_checksum_ = checksum(p.H.data(), n_, n_, true);
  c_checksum_ =
      checksum(p.C.data(), n_ineq_, n_, false) + 3 * checksum(p.A_eq.data(), n_eq_, n_, false);
}

bool QpSolver::Workspace::timeUp() const noexcept {
  return has_deadline_ && std::chrono::steady_clock::now() > deadline_;
}

bool QpSolver::Workspace::dimensionsMatch(const QpProblem& p) const noexcept {
  const auto n = static_cast<Eigen::Index>(n_);
  if (p.H.rows() != n || p.H.cols() != n || p.f.size() != n) return false;
  if (p.l.size() != n || p.u.size() != n) return false;
  if (p.A_eq.rows() != n_eq_ || p.b_eq.size() != n_eq_) return false;
  if (n_eq_ > 0 && p.A_eq.cols() != n) return false;
  if (p.C.rows() != n_ineq_ || p.l_c.size() != n_ineq_ || p.u_c.size() != n_ineq_) return false;
  if (n_ineq_ > 0 && p.C.cols() != n) return false;
  return true;
}

// Scales every row of A_eq and C to unit Euclidean norm (the scale is undone in the
// multipliers). A non-finite norm means a NaN or Inf entry (or an overflow): invalid input.
bool QpSolver::Workspace::scaleRows(const QpProblem& p) noexcept {
  sumSquaresOfRows(p.C.data(), n_ineq_, n_, row_scale_.data(), c_pattern_.data());
  sumSquaresOfRows(p.A_eq.data(), n_eq_, n_, eq_scale_.data(), nullptr);
  return inverseRootsOrZero(row_scale_.data(), n_ineq_) &&
         inverseRootsOrZero(eq_scale_.data(), n_eq_);
}

// H = L L' by a left-looking Cholesky on the lower triangle; J = L^{-T}. When a pivot is tiny
// (H singular to working precision) the factorisation is redone for H + rho I and the solve
// runs proximal-point iterations.
bool QpSolver::Workspace::factorHessian(const QpProblem& p) noexcept {
  const int n = n_;
  // No separate finiteness check: a NaN or Inf in the lower triangle of H reaches the pivot of
  // its row (through L(i, j)^2), so both factorisations below fail and H is rejected.
  double max_diag = 1.0;
  for (int j = 0; j < n; ++j) max_diag = std::max(max_diag, std::abs(p.H(j, j)));
  h_scale_ = max_diag;
  const double pivot_floor = settings_.singular_tolerance * max_diag;
  auto cholesky = [&](double shift) {
    return choleskyKernel(p.H.data(), n, shift, pivot_floor, np_.data(), L_.data());
  };
  proximal_ = false;
  rho_ = 0.0;
  if (!cholesky(0.0)) {
    // H + rho I for the smallest rho of the ladder rho_0, 10 rho_0, ... <= rho_max that
    // factorises: a negative eigenvalue of H at the level of the rounding of its data is
    // absorbed; below -rho_max (relative) H is not convex (or holds a NaN or Inf).
    proximal_ = true;
    const double rho_max = settings_.proximal_rho_max * max_diag * (1.0 + 1e-12);
    rho_ = settings_.proximal_rho * max_diag;
    while (!cholesky(rho_)) {
      if (rho_ >= rho_max) return false;
      rho_ = std::min(10.0 * rho_, rho_max);
    }
  }
  // L^{-T} straight into J_: the start of the solve (see resetFactorisation).
  inverseTransposeKernel(L_.data(), n, np_.data(), J_.data());
  j_is_inverse_ = true;
  return true;
}

// Scaled row bounds and variable bounds; +-inf where there is no bound. Detects l > u and
// inconsistent zero rows.
QpStatus QpSolver::Workspace::prepareBounds(const QpProblem& p) noexcept {
  const double big = settings_.infinity;
  const double tol = settings_.primal_tolerance;
  if (!allFinite(p.f) || !allFinite(p.b_eq) || !std::isfinite(p.objective_constant) ||
      !noNaN(p.l_c) || !noNaN(p.u_c) || !noNaN(p.l) || !noNaN(p.u)) {
    return QpStatus::kInvalidInput;
  }
  const bool rows_bad = scaledBounds(p.l_c.data(), p.u_c.data(), row_scale_.data(), n_ineq_, big,
                                     tol, lo_.data(), hi_.data(), lo_tol_.data(), hi_tol_.data());
  const bool bounds_bad =
      scaledBounds(p.l.data(), p.u.data(), ones_.data(), n_, big, tol, lo_.data() + n_ineq_,
                   hi_.data() + n_ineq_, lo_tol_.data() + n_ineq_, hi_tol_.data() + n_ineq_);
  bool infeasible = rows_bad || bounds_bad;
  for (int i = 0; i < n_eq_; ++i) {
    if (eq_scale_[i] == 0.0 && std::abs(p.b_eq[i]) > tol) infeasible = true;
  }
  return infeasible ? QpStatus::kInfeasible : QpStatus::kSolved;
}

void QpSolver::Workspace::resetFactorisation() noexcept {
  // Any J with J J' = H^{-1} starts the method, so the updated J of the last solve would do; the
  // triangular L^{-T} is restored because it keeps the warm-start reflections short.
  if (!j_is_inverse_) {
    inverseTransposeKernel(L_.data(), n_, np_.data(), J_.data());
    j_is_inverse_ = true;
  }
  q_ = 0;
  q_eq_ = 0;
  std::fill(state_.begin(), state_.end(), std::int8_t{0});
  inactive_.setOnes();
}

double QpSolver::Workspace::rhsOf(int id, int side) const noexcept {
  if (id < n_eq_) return problem_->b_eq[id] * eq_scale_[id];
  const int k = id - n_eq_;
  return side > 0 ? lo_[k] : -hi_[k];
}

// d = J' n for the normal n of constraint `id` on `side`.
void QpSolver::Workspace::computeD(int id, int side) noexcept {
  const QpProblem& p = *problem_;
  const int bound0 = n_eq_ + n_ineq_;
  if (id >= bound0) {  // a bound: n = side e_j, so d is row j of J
    const int j = id - bound0;
    const double sgn = side;
    for (int k = 0; k < n_; ++k) d_[k] = sgn * J_(j, k);
    return;
  }
  if (id < n_eq_) {
    const double s = eq_scale_[id];
    for (int k = 0; k < n_; ++k) np_[k] = s * p.A_eq(id, k);
  } else {
    const int i = id - n_eq_;
    const double s = side * row_scale_[i];
    for (int k = 0; k < n_; ++k) np_[k] = s * p.C(i, k);
  }
  // The runs of nonzeros of n: few short runs make d a sum of short dot products.
  int runs = 0, nnz = 0;
  for (int k = 0; k < n_;) {
    if (np_[k] == 0.0) {
      ++k;
      continue;
    }
    int e = k + 1;
    while (e < n_ && np_[e] != 0.0) ++e;
    if (runs < kMaxRuns) {
      run_start_[runs] = k;
      run_len_[runs] = e - k;
    }
    ++runs;
    nnz += e - k;
    k = e;
  }
  if (nnz <= 4) {  // a few nonzeros: d = sum_k n_k J(k, :), a combination of rows of J
    d_.setZero();
    for (int r = 0; r < std::min(runs, kMaxRuns); ++r) {
      for (int k = run_start_[r]; k < run_start_[r] + run_len_[r]; ++k) {
        const double nk = np_[k];
        const double* row = J_.data() + k;
        for (int j = 0; j < n_; ++j) d_[j] += nk * row[static_cast<Eigen::Index>(j) * n_];
      }
    }
  } else if (runs <= kMaxRuns && 4 * nnz <= n_) {
    gemvTransposedRuns(J_.data(), n_, n_, np_.data(), run_start_.data(), run_len_.data(), runs,
                       d_.data());
  } else {
    gemvTransposed(J_.data(), n_, n_, np_.data(), d_.data());
  }
}

// Adds the constraint whose d = J' n is in d_: one Householder reflection P on the columns
// q..n-1 of J maps d(q..n-1) to (alpha, 0, ..., 0) (Powell's sequence of Givens rotations gives the
// same J up to signs, in more flops and with a serial chain of square roots), then
// (d(0..q-1), alpha) becomes column q of R. The columns of active constraints are untouched, as
// their normals are orthogonal to the columns q..n-1 of J.
void QpSolver::Workspace::addColumn(int id, int side, double multiplier) noexcept {
  const int n = n_;
  const int q = q_;
  double* d = d_.data();
  j_is_inverse_ = false;
  double tail2 = 0.0;
  for (int k = q + 1; k < n; ++k) tail2 += d[k] * d[k];
  if (tail2 > 0.0) {
    const double norm = std::sqrt(d[q] * d[q] + tail2);
    const double alpha = d[q] >= 0.0 ? -norm : norm;
    d[q] -= alpha;  // v = d(q..n-1) - alpha e_1
    const double beta = 1.0 / (norm * (norm + std::abs(d[q] + alpha)));  // 2 / v'v
    const int len = n - q;
    double* __restrict w = z_.data();
    const double* v = d + q;
    gemvSparseX(J_.data() + static_cast<Eigen::Index>(q) * n, n, len, v, w);
    for (int k = 0; k < n; ++k) w[k] *= beta;
    rankOneUpdate(J_.data() + static_cast<Eigen::Index>(q) * n, n, len, v, w);
    d[q] = alpha;
  }
  double* rq = R_.data() + static_cast<Eigen::Index>(q_) * n;
  for (int i = 0; i <= q_; ++i) rq[i] = d[i];
  active_id_[q_] = id;
  active_side_[q_] = static_cast<std::int8_t>(side);
  u_[q_] = multiplier;
  state_[id] = static_cast<std::int8_t>(side);
  if (id >= n_eq_) inactive_[id - n_eq_] = 0.0;
  ++q_;
  if (id < n_eq_) ++q_eq_;
}

// Removes the constraint at active position `pos` (an inequality): its column leaves R, the
// Hessenberg remainder is made triangular again by rotations of rows of R and columns of J.
void QpSolver::Workspace::dropPosition(int pos) noexcept {
  const int n = n_;
  const int q = q_;
  j_is_inverse_ = false;
  state_[active_id_[pos]] = 0;
  inactive_[active_id_[pos] - n_eq_] = 1.0;  // only inequalities are dropped
  for (int j = pos; j < q - 1; ++j) {
    double* dst = R_.data() + static_cast<Eigen::Index>(j) * n;
    const double* src = dst + n;
    for (int i = 0; i <= j + 1; ++i) dst[i] = src[i];
    active_id_[j] = active_id_[j + 1];
    active_side_[j] = active_side_[j + 1];
    u_[j] = u_[j + 1];
  }
  for (int j = pos; j < q - 1; ++j) {
    double cc = R_(j, j);
    double ss = R_(j + 1, j);
    if (ss == 0.0) continue;
    const double h = std::sqrt(cc * cc + ss * ss);
    cc /= h;
    ss /= h;
    R_(j + 1, j) = 0.0;
    if (cc < 0.0) {
      cc = -cc;
      ss = -ss;
      R_(j, j) = -h;
    } else {
      R_(j, j) = h;
    }
    const double xny = ss / (1.0 + cc);
    for (int k = j + 1; k < q - 1; ++k) {
      const double t1 = R_(j, k);
      const double t2 = R_(j + 1, k);
      const double na = t1 * cc + t2 * ss;
      R_(j, k) = na;
      R_(j + 1, k) = xny * (t1 + na) - t2;
    }
    double* a = J_.data() + static_cast<Eigen::Index>(j) * n;
    rotatePair(a, a + n, n, cc, ss, xny);
  }
  --q_;
}

// The minimiser on the active set and its multipliers, from the factorisation:
//   w = J' f,  R' v = b_W,  x = J1 v - J2 w2,  R u = v + w1.
void QpSolver::Workspace::recomputePrimalDual() noexcept {
  const int n = n_;
  const int q = q_;
  gemvTransposed(J_.data(), n, n, f_eff_.data(), w_.data());
  double* v = r_.data();
  for (int i = 0; i < q; ++i) {  // forward substitution with R' (lower)
    const double* ri = R_.data() + static_cast<Eigen::Index>(i) * n;
    double sum = rhsOf(active_id_[i], active_side_[i]);
    for (int k = 0; k < i; ++k) sum -= ri[k] * v[k];
    v[i] = sum / ri[i];
  }
  for (int i = 0; i < q; ++i) d_[i] = v[i];
  for (int i = q; i < n; ++i) d_[i] = -w_[i];
  gemvColumnMajor(J_.data(), n, n, d_.data(), x_.data());
  for (int i = 0; i < q; ++i) u_[i] = v[i] + w_[i];
  upperSolve(R_.data(), n, q, u_.data());  // R u = v + w1
}

// Drops inequalities with a negative multiplier (the most negative first) until the point is
// dual feasible, which the dual method needs as its start. Returns the number of drops.
int QpSolver::Workspace::makeDualFeasible() noexcept {
  int drops = 0;
  while (true) {
    double umax = 1.0;
    for (int k = 0; k < q_; ++k) umax = std::max(umax, std::abs(u_[k]));
    const double floor = -settings_.dual_tolerance * umax;
    int worst = -1;
    double worst_u = floor;
    for (int k = q_eq_; k < q_; ++k) {
      if (u_[k] < worst_u) {
        worst_u = u_[k];
        worst = k;
      }
    }
    if (worst < 0) return drops;
    dropPosition(worst);
    ++drops;
    recomputePrimalDual();
  }
}

bool QpSolver::Workspace::equalitiesConsistent() const noexcept {
  // An equality skipped as linearly dependent must hold at x (it is a combination of active
  // ones, so it holds everywhere on their affine set or nowhere).
  const QpProblem& p = *problem_;
  const double tol = settings_.dependent_equality_tolerance;
  for (int i = 0; i < n_eq_; ++i) {
    if (state_[i] != 0 || eq_scale_[i] == 0.0) continue;
    const double b = p.b_eq[i] * eq_scale_[i];
    const double v = p.A_eq.row(i).dot(x_) * eq_scale_[i];
    if (std::abs(v - b) > tol * std::max(1.0, std::abs(b))) return false;
  }
  return true;
}

// 1 / ||L^{-1} n|| for the unit normal n of row or bound k (k < n_ineq: row k of C scaled, else
// e_{k - n_ineq}), i.e. 1 / sqrt(n' (H + rho I)^{-1} n): cached until H or C changes. Forward
// substitution from the first nonzero of n, column by column of L (contiguous AXPYs).
double QpSolver::Workspace::metricInverse(int k) noexcept {
  double& cached = metric_inv_[k];
  if (cached < kInf) return cached;
  const int n = n_;
  double* y = metric_y_.data();
  int first = 0;
  if (k < n_ineq_) {
    const double s = row_scale_[k];
    for (int j = 0; j < n; ++j) y[j] = s * problem_->C(k, j);
    while (first < n && y[first] == 0.0) ++first;
  } else {
    first = k - n_ineq_;
    for (int j = 0; j < n; ++j) y[j] = j == first ? 1.0 : 0.0;
  }
  double norm2 = 0.0;
  for (int j = first; j < n; ++j) {
    const double* lj = L_.data() + static_cast<Eigen::Index>(j) * n;
    const double yj = y[j] / lj[j];
    norm2 += yj * yj;
    for (int i = j + 1; i < n; ++i) y[i] -= yj * lj[i];
  }
  cached = norm2 > 0.0 && std::isfinite(norm2) ? 1.0 / std::sqrt(norm2) : 1.0;
  return cached;
}

// metric_inv_ of the violated rows of C (score > 0; in blocks of four rows): ||L^{-1} n||^2 =
// n' (H + rho I)^{-1} n = ||J' n||^2 for any J with J J' = (H + rho I)^{-1}, so it is the row sum
// of squares of C J (J = L^{-T} is upper triangular until a constraint is added, and the zero
// blocks of C are skipped), times the row scale squared.
void QpSolver::Workspace::metricOfViolatedRows(const double* score) noexcept {
  double* norm2 = metric_rows_.data();
  for (int i = 0; i < n_ineq_; ++i) norm2[i] = -1.0;
  rowSquaresOfProduct(problem_->C.data(), n_ineq_, n_, J_.data(), n_, j_is_inverse_,
                      c_pattern_.data(), score, norm2);
  for (int i = 0; i < n_ineq_; ++i) {
    if (norm2[i] < 0.0) continue;
    const double v = norm2[i] * row_scale_[i] * row_scale_[i];
    metric_inv_[i] = v > 0.0 && std::isfinite(v) ? 1.0 / std::sqrt(v) : 1.0;
  }
}

// The index (into the rows then bounds) of the violated constraint with the largest violation
// divided by ||L^{-1} n||: the distance of x to the constraint in the metric of H, i.e. the
// step that adding it alone would take, as the rows of DAQP's M = A R^{-1} are normalised
// (Arnstroem, Bemporad, Axehill 2022). The Euclidean violation (score, of unit-norm rows) ignores
// how costly a constraint is to satisfy: on the controller's traffic QPs it picks rows that H
// makes cheap first and removes them again later (95 against 41 active-set changes,
// docs/qp_solver.md). Ties go to the lowest index.
int QpSolver::Workspace::mostViolatedInMetric(const double* score) noexcept {
  const int total = n_ineq_ + n_;
  double* metric = metric_inv_.data();
  // An uncached metric is +inf: score * metric is +inf for a violated constraint without one,
  // 0 or NaN (ignored by maxProduct) for one that is not violated.
  double best_w = maxProduct(score, metric, total);
  if (best_w == kInf) {
    // Many violated rows without a metric (a cold start: about half the rows are violated at
    // the unconstrained minimiser): those at once, in vectorised sweeps; the rest one by one.
    int missing = 0;
    for (int k = 0; k < n_ineq_; ++k) missing += score[k] > 0.0 && metric[k] == kInf ? 1 : 0;
    if (missing > 0 && 8 * missing >= n_ineq_) metricOfViolatedRows(score);
    for (int k = 0; k < total; ++k) {
      if (score[k] > 0.0 && metric[k] == kInf) metricInverse(k);
    }
    best_w = maxProduct(score, metric, total);
  }
  int best = 0;
  if (best_w > 0.0) {
    while (!(score[best] * metric[best] == best_w)) ++best;
  } else {  // not reached: some score is > 0 and every metric is > 0
    while (!(score[best] > 0.0)) ++best;
  }
  return best;
}

// The dual iterations of Goldfarb & Idnani (1983), steps 1-3: pick the most violated constraint
// (in the metric of H^{-1}, see mostViolatedInMetric; ties to the lowest id), step along the primal
// direction z = J2 J2' n and the dual direction r = R^{-1} J1' n, partial steps drop the blocking
// constraint, a full step adds it. No blocking constraint and no primal direction proves
// infeasibility.
QpStatus QpSolver::Workspace::dualIterations(int& iterations) noexcept {
  const QpProblem& p = *problem_;
  const int n = n_;
  const int m = n_ineq_;
  const double ptol = settings_.primal_tolerance;
  const double dep2 = settings_.linear_dependence_tolerance * settings_.linear_dependence_tolerance;
  bool refined = false;
  while (true) {
    if (m > 0) gemvBlockSparse(p.C.data(), m, n, c_pattern_.data(), x_.data(), cx_.data());
    // The most violated inactive constraint (ties to the lowest id), rows and bounds alike.
    const double* lo_t = lo_tol_.data();
    const double* hi_t = hi_tol_.data();
    double* score = score_.data();
    const double row_best = violationScores(cx_.data(), row_scale_.data(), lo_.data(), hi_.data(),
                                            lo_t, hi_t, inactive_.data(), m, score);
    const double bound_best =
        violationScores(x_.data(), ones_.data(), lo_.data() + m, hi_.data() + m, lo_t + m, hi_t + m,
                        inactive_.data() + m, n, score + m);
    const double best_viol = std::max(row_best, bound_best);
    if (!std::isfinite(best_viol)) return QpStatus::kNumericalError;
    int best = -1;
    int best_side = 0;
    double best_s = 0.0;  // n'x - b of the chosen constraint (negative)
    if (best_viol > 0.0) {
      const int k = mostViolatedInMetric(score);
      best = n_eq_ + k;
      best_s = -score[k];
      const double v = k < m ? cx_[k] * row_scale_[k] : x_[k - m];
      best_side = v < lo_t[k] ? 1 : -1;
    }
    if (best < 0) {
      // For the primal residual: the largest violation at the scan, and how far x is from it.
      auto scanRaw = [&](const double* x_scan) {
        const double rows =
            m > 0 ? rawViolation(cx_.data(), row_scale_.data(), lo_.data(), hi_.data(), m) : 0.0;
        return std::max(rows,
                        rawViolation(x_scan, ones_.data(), lo_.data() + m, hi_.data() + m, n));
      };
      if (refined) {
        scan_raw_ = scanRaw(x_.data());
        scan_move_ = 0.0;  // the scan was at x
        return QpStatus::kSolved;
      }
      // Re-derive x and u from the factorisation, removing the drift of the updates x += t z.
      // Rows have unit norm, so when x moves by less than ptol / 10 (Euclidean) no violation
      // grows by more than that and the check just made still holds.
      np_ = x_;
      recomputePrimalDual();
      const int drops = makeDualFeasible();
      iterations += drops;
      const double move2 = (x_ - np_).squaredNorm();
      if (drops == 0 && move2 <= 0.01 * ptol * ptol) {
        scan_raw_ = scanRaw(np_.data());
        scan_move_ = std::sqrt(move2);
        return QpStatus::kSolved;
      }
      refined = true;
      continue;
    }
    refined = false;

    double u_p = 0.0;
    double s_p = best_s;
    while (true) {
      if (iterations >= max_iterations_) return QpStatus::kIterationLimit;
      if ((iterations & 15) == 15 && timeUp()) return QpStatus::kTimeLimit;
      computeD(best, best_side);
      const int q = q_;
      double d2 = 0.0, dz2 = 0.0;
      for (int k = 0; k < q; ++k) d2 += d_[k] * d_[k];
      for (int k = q; k < n; ++k) dz2 += d_[k] * d_[k];
      d2 += dz2;
      // r = R^{-1} d1
      for (int i = 0; i < q; ++i) r_[i] = d_[i];
      upperSolve(R_.data(), n, q, r_.data());
      double rmax = 1.0;
      for (int i = 0; i < q; ++i) rmax = std::max(rmax, std::abs(r_[i]));
      const double rtol = settings_.direction_tolerance * rmax;
      double t1 = kInf;
      int block = -1;
      for (int k = q_eq_; k < q; ++k) {
        if (r_[k] > rtol) {
          const double ratio = u_[k] / r_[k];
          if (ratio < t1) {
            t1 = ratio;
            block = k;
          }
        }
      }
      const bool has_direction = dz2 > dep2 * d2 && dz2 > 0.0;
      const double t2 = has_direction ? -s_p / dz2 : kInf;
      if (block < 0 && !has_direction) return QpStatus::kInfeasible;
      if (!has_direction) {  // a step in the dual space only
        for (int k = 0; k < q; ++k) u_[k] -= t1 * r_[k];
        u_p += t1;
        dropPosition(block);
        ++iterations;
        continue;
      }
      const double t = std::min(t1, t2);
      if (!std::isfinite(t)) return QpStatus::kNumericalError;
      gemvColumnMajor(J_.data() + static_cast<Eigen::Index>(q) * n, n, n - q, d_.data() + q,
                      z_.data());
      x_.noalias() += t * z_;
      for (int k = 0; k < q; ++k) u_[k] -= t * r_[k];
      u_p += t;
      s_p += t * dz2;
      ++iterations;
      if (t2 <= t1) {
        addColumn(best, best_side, u_p);
        break;
      }
      dropPosition(block);
    }
  }
}

// The index of the first nonzero of row i of C (n if none), skipping the column groups whose
// block of rows is zero in the pattern (C is column-major: a row is read with a large stride).
int QpSolver::Workspace::firstNonzeroOfRow(const QpProblem& p, int i) const noexcept {
  const int blocks = numRowBlocks(n_ineq_);
  const int b = i / kRowBlock;
  for (int g = 0; g < numColumnGroups(n_); ++g) {
    if (c_pattern_[static_cast<std::size_t>(g) * blocks + b] == 0) continue;
    for (int j = 4 * g; j < std::min(n_, 4 * g + 4); ++j) {
      if (p.C(i, j) != 0.0) return j;
    }
  }
  return n_;
}

bool QpSolver::Workspace::sameWorkingSet(const WorkingSet& warm) const noexcept {
  for (int i = 0; i < n_ineq_; ++i) {
    const std::int8_t s = state_[n_eq_ + i];
    const ActiveSide w = warm.rows[i];
    if ((s == 0) != (w == ActiveSide::kInactive)) return false;
    if (s != 0 && (s > 0) != (w == ActiveSide::kLower)) return false;
  }
  const int bound0 = n_eq_ + n_ineq_;
  for (int j = 0; j < n_; ++j) {
    const std::int8_t s = state_[bound0 + j];
    const ActiveSide w = warm.bounds[j];
    if ((s == 0) != (w == ActiveSide::kInactive)) return false;
    if (s != 0 && (s > 0) != (w == ActiveSide::kLower)) return false;
  }
  return true;
}

const QpResult& QpSolver::Workspace::run(const QpProblem& p, const WorkingSet* warm,
                                         unsigned changed) noexcept {
  using Clock = std::chrono::steady_clock;
  const auto t_start = Clock::now();
  auto since = [&](Clock::time_point t) {
    return std::chrono::duration<double, std::micro>(Clock::now() - t).count();
  };
  has_deadline_ = settings_.time_limit_s > 0.0;
  if (has_deadline_) {
    // At most a day, so that the conversion to clock ticks cannot overflow.
    const double budget_s = std::min(settings_.time_limit_s, 86400.0);
    deadline_ = t_start + std::chrono::duration_cast<Clock::duration>(
                              std::chrono::duration<double>(budget_s));
  }
  result_.iterations = 0;
  result_.proximal_iterations = 0;
  scan_move_ = -1.0;
  problem_ = &p;
  auto reject = [&](QpStatus status) -> const QpResult& {
    finishWithoutSolve(status);
    result_.setup_time_us = result_.solve_time_us = since(t_start);
    return result_;
  };
  if (!dimensionsMatch(p) || (warm != nullptr && (static_cast<int>(warm->rows.size()) != n_ineq_ ||
                                                  static_cast<int>(warm->bounds.size()) != n_))) {
    return reject(QpStatus::kInvalidInput);
  }
  // What the cached factors can be reused for: nothing after a rejected solve.
  const bool new_h = (changed & kUpdateH) != 0 || !factor_valid_;
  const bool new_c = (changed & kUpdateC) != 0 || !factor_valid_;
  if (check_unchanged_ && !(new_h && new_c) && dataChanged(p, changed)) {
    factor_valid_ = false;
    return reject(QpStatus::kInvalidInput);
  }
  if (new_h || new_c) {
    factor_valid_ = false;
    active_valid_ = false;
    if (new_c && !scaleRows(p)) return reject(QpStatus::kInvalidInput);
    if (new_h && !factorHessian(p)) return reject(QpStatus::kInvalidInput);
    metric_inv_.setConstant(kInf);  // recomputed on demand
    factor_valid_ = true;
    if (check_unchanged_) storeChecksums(p);
  }
  QpStatus status = prepareBounds(p);
  if (status != QpStatus::kSolved) return reject(status);

  int iterations = 0;
  // The working set to start from: the current factorisation when it matches, else rebuilt.
  bool keep = active_valid_ && warm != nullptr && sameWorkingSet(*warm);
  if (keep) {
    for (int k = q_eq_; k < q_; ++k) {
      if (!std::isfinite(rhsOf(active_id_[k], active_side_[k]))) keep = false;
    }
  }
  if (!keep) {
    resetFactorisation();
    const double dep2 =
        settings_.linear_dependence_tolerance * settings_.linear_dependence_tolerance;
    auto tryAdd = [&](int id, int side) {
      if (q_ >= n_) return;
      computeD(id, side);
      double d2 = 0.0, dz2 = 0.0;
      for (int k = 0; k < q_; ++k) d2 += d_[k] * d_[k];
      for (int k = q_; k < n_; ++k) dz2 += d_[k] * d_[k];
      d2 += dz2;
      if (dz2 > dep2 * d2 && dz2 > 0.0) addColumn(id, side, 0.0);
    };
    for (int i = 0; i < n_eq_; ++i) {
      if (eq_scale_[i] != 0.0) tryAdd(i, 1);
    }
    if (warm != nullptr) {
      // The warm constraints by decreasing index of the first nonzero of their normal (a bound
      // on x_j: j), ties by id. Row j of L^{-T} is zero left of column j, so a normal whose
      // first nonzero is at p gives d = J' n zero on the columns of L^{-T} left of p that earlier
      // additions (all with first nonzeros >= p) left untouched: the reflection then mixes only
      // the columns q and p..n-1 of J. For the slacks and input-rate rows of an MPC problem that
      // is a few columns instead of all of them.
      const int bound0 = n_eq_ + n_ineq_;
      int count = 0;
      for (int j = 0; j < n_; ++j) {
        const ActiveSide s = warm->bounds[j];
        if (s == ActiveSide::kLower && lo_[n_ineq_ + j] > -kInf)
          warm_order_[count++] = {j, bound0 + j, 1};
        if (s == ActiveSide::kUpper && hi_[n_ineq_ + j] < kInf)
          warm_order_[count++] = {j, bound0 + j, -1};
      }
      for (int i = 0; i < n_ineq_; ++i) {
        const ActiveSide s = warm->rows[i];
        const bool lower = s == ActiveSide::kLower && lo_[i] > -kInf;
        const bool upper = s == ActiveSide::kUpper && hi_[i] < kInf;
        if (!lower && !upper) continue;
        warm_order_[count++] = {firstNonzeroOfRow(p, i), n_eq_ + i, lower ? 1 : -1};
      }
      std::sort(warm_order_.begin(), warm_order_.begin() + count,
                [](const WarmEntry& a, const WarmEntry& b) {
                  return a.first != b.first ? a.first > b.first : a.id < b.id;
                });
      for (int k = 0; k < count; ++k) tryAdd(warm_order_[k].id, warm_order_[k].side);
    }
  }
  active_valid_ = true;
  result_.setup_time_us = since(t_start);

  f_eff_ = p.f;
  x_prev_.setZero();
  recomputePrimalDual();
  if (!equalitiesConsistent()) {
    status = QpStatus::kInfeasible;
  } else {
    iterations += makeDualFeasible();
    status = dualIterations(iterations);
    if (proximal_ && status == QpStatus::kSolved) status = proximalIterations(iterations);
  }
  result_.iterations = iterations;
  finish(status, p);
  result_.solve_time_us = since(t_start);
  return result_;
}

// Proximal-point iterations: x_{k+1} = argmin f(x) + rho/2 ||x - x_k||^2, each warm started from
// the last working set with the same factorisation of H + rho I (only f changes). The first one
// has been solved; each counts as one iteration.
QpStatus QpSolver::Workspace::proximalIterations(int& iterations) noexcept {
  const QpProblem& p = *problem_;
  int outer = 1;
  ++iterations;
  double fmax = 1.0;
  for (int j = 0; j < n_; ++j) fmax = std::max(fmax, std::abs(p.f[j]));
  const double prox_stop = settings_.proximal_tolerance * fmax;
  QpStatus status = QpStatus::kSolved;
  while (true) {
    // x_{k+1} is the exact solution of the QP with f + rho (x_{k+1} - x_k): stop when that
    // perturbation of f is negligible.
    double dx = 0.0;
    for (int j = 0; j < n_; ++j) dx = std::max(dx, std::abs(x_[j] - x_prev_[j]));
    if (rho_ * dx <= prox_stop) break;
    if (outer >= 2 && unboundedDirection()) {
      status = QpStatus::kUnbounded;
      break;
    }
    if (outer >= settings_.max_proximal_iterations || iterations >= max_iterations_) {
      status = QpStatus::kIterationLimit;
      break;
    }
    if (timeUp()) {
      status = QpStatus::kTimeLimit;
      break;
    }
    ++outer;
    ++iterations;
    x_prev_ = x_;
    f_eff_.noalias() = p.f - rho_ * x_prev_;
    recomputePrimalDual();
    iterations += makeDualFeasible();
    status = dualIterations(iterations);
    if (status != QpStatus::kSolved) break;
  }
  result_.proximal_iterations = outer;
  return status;
}

// Whether the last proximal step d = x_{k+1} - x_k certifies unboundedness (dual infeasibility,
// as in OSQP: G. Banjac, P. Goulart, B. Stellato, S. Boyd, "Infeasibility detection in the
// alternating direction method of multipliers for convex optimization", JOTA 183, 2019):
// H d = 0, f'd < 0 and d a recession direction of the constraints, all relative to ||d||_inf.
// On an unbounded problem the proximal steps converge to such a direction (of length ~ 1/rho).
bool QpSolver::Workspace::unboundedDirection() noexcept {
  const QpProblem& p = *problem_;
  const double tol = settings_.unbounded_tolerance;
  z_ = x_ - x_prev_;
  const double dn = z_.cwiseAbs().maxCoeff();
  if (!(dn > 0.0) || !std::isfinite(dn)) return false;
  double fmax = 1.0;
  for (int j = 0; j < n_; ++j) fmax = std::max(fmax, std::abs(p.f[j]));
  if (!(p.f.dot(z_) < -tol * fmax * dn)) return false;
  w_.noalias() = p.H.selfadjointView<Eigen::Lower>() * z_;
  if (!(w_.cwiseAbs().maxCoeff() <= tol * h_scale_ * dn)) return false;
  for (int i = 0; i < n_eq_; ++i) {
    if (std::abs(p.A_eq.row(i).dot(z_)) * eq_scale_[i] > tol * dn) return false;
  }
  // C d into cx_ (the next violation scan overwrites it); lo_/hi_ are infinite for no bound.
  if (n_ineq_ > 0)
    gemvBlockSparse(p.C.data(), n_ineq_, n_, c_pattern_.data(), z_.data(), cx_.data());
  for (int i = 0; i < n_ineq_; ++i) {
    const double v = cx_[i] * row_scale_[i];
    if ((lo_[i] > -kInf && v < -tol * dn) || (hi_[i] < kInf && v > tol * dn)) return false;
  }
  for (int j = 0; j < n_; ++j) {
    const double v = z_[j];
    if ((lo_[n_ineq_ + j] > -kInf && v < -tol * dn) || (hi_[n_ineq_ + j] < kInf && v > tol * dn))
      return false;
  }
  return true;
}

// A result that reports no x (zeros), no multipliers and an empty working set: for problems
// rejected before the iterations, so that nothing of an earlier solve is passed on.
void QpSolver::Workspace::finishWithoutSolve(QpStatus status) noexcept {
  result_.status = status;
  result_.x.setZero();
  result_.y_eq.setZero();
  result_.y_c.setZero();
  result_.y_bounds.setZero();
  result_.objective = 0.0;
  result_.primal_residual = QpResult::kNoResidual;
  result_.dual_residual = QpResult::kNoResidual;
  result_.working_set.clear();
}

// The primal and dual residuals of result_ (see QpResult); w_ holds H x. When the last
// violation scan was at a point scan_move_ (Euclidean) away from x, the rows and bounds are taken
// from it: rows have unit norm, so no scaled row value moved by more than scan_move_, and a raw
// violation is at least the relative one (divided by max(1, |bound|) >= 1). When that upper bound
// exceeds the tolerance, or there was no scan at x (scan_move_ < 0), the relative violations are
// computed at x.
void QpSolver::Workspace::computeResiduals() noexcept {
  const QpProblem& p = *problem_;
  const int m = n_ineq_;
  double primal = scan_move_ >= 0.0 ? scan_raw_ + scan_move_ : kInf;
  if (!(primal <= settings_.primal_tolerance)) {
    double* scratch = score_.data();  // free after the iterations
    if (m > 0) gemvBlockSparse(p.C.data(), m, n_, c_pattern_.data(), x_.data(), cx_.data());
    primal = std::max(
        relativeViolation(cx_.data(), row_scale_.data(), lo_.data(), hi_.data(), m, scratch),
        relativeViolation(x_.data(), ones_.data(), lo_.data() + m, hi_.data() + m, n_, scratch));
  }
  for (int i = 0; i < n_eq_; ++i) {
    const double s = eq_scale_[i];
    if (s == 0.0) continue;
    const double b = p.b_eq[i] * s;
    primal = std::max(primal, std::abs(p.A_eq.row(i).dot(x_) * s - b) / std::max(1.0, std::abs(b)));
  }
  result_.primal_residual = primal;
  // Stationarity H x + f + A_eq'y_eq + C'y_c + y_bounds, with the multipliers of result_: only
  // active constraints have one. C'y_c column by column over the active rows (in increasing
  // address order: C is column-major).
  int rows_active = 0;
  for (int k = 0; k < q_; ++k) {
    const int id = active_id_[k];
    if (id >= n_eq_ && id < n_eq_ + m) {
      warm_order_[rows_active].id = id - n_eq_;
      r_[rows_active++] = result_.y_c[id - n_eq_];
    }
  }
  int j = 0;
  const auto ld = static_cast<std::ptrdiff_t>(m);
  for (; j + 4 <= n_; j += 4) {  // four independent sums: the gathers overlap
    const double* c0 = p.C.data() + j * ld;
    double s0 = result_.y_bounds[j], s1 = result_.y_bounds[j + 1];
    double s2 = result_.y_bounds[j + 2], s3 = result_.y_bounds[j + 3];
    for (int t = 0; t < rows_active; ++t) {
      const std::ptrdiff_t i = warm_order_[t].id;
      const double y = r_[t];
      s0 += c0[i] * y;
      s1 += c0[ld + i] * y;
      s2 += c0[2 * ld + i] * y;
      s3 += c0[3 * ld + i] * y;
    }
    z_[j] = s0;
    z_[j + 1] = s1;
    z_[j + 2] = s2;
    z_[j + 3] = s3;
  }
  for (; j < n_; ++j) {
    const double* col = p.C.data() + j * ld;
    double sum = result_.y_bounds[j];
    for (int t = 0; t < rows_active; ++t) sum += col[warm_order_[t].id] * r_[t];
    z_[j] = sum;
  }
  for (int i = 0; i < n_eq_; ++i) z_.noalias() += result_.y_eq[i] * p.A_eq.row(i).transpose();
  double scale = 1.0, dual = 0.0;
  for (int j = 0; j < n_; ++j) {
    scale = std::max({scale, std::abs(w_[j]), std::abs(p.f[j]), std::abs(z_[j])});
    dual = std::max(dual, std::abs(w_[j] + p.f[j] + z_[j]));
  }
  result_.dual_residual = dual / scale;
}

void QpSolver::Workspace::finish(QpStatus status, const QpProblem& p) noexcept {
  result_.x = x_;
  result_.y_eq.setZero();
  result_.y_c.setZero();
  result_.y_bounds.setZero();
  WorkingSet& ws = result_.working_set;
  std::fill(ws.rows.begin(), ws.rows.end(), ActiveSide::kInactive);
  std::fill(ws.bounds.begin(), ws.bounds.end(), ActiveSide::kInactive);
  const int bound0 = n_eq_ + n_ineq_;
  for (int k = 0; k < q_; ++k) {
    const int id = active_id_[k];
    const int side = active_side_[k];
    if (id < n_eq_) {
      result_.y_eq[id] = -u_[k] * eq_scale_[id];
    } else if (id < bound0) {
      result_.y_c[id - n_eq_] = -u_[k] * side * row_scale_[id - n_eq_];
      ws.rows[id - n_eq_] = side > 0 ? ActiveSide::kLower : ActiveSide::kUpper;
    } else {
      result_.y_bounds[id - bound0] = -u_[k] * side;
      ws.bounds[id - bound0] = side > 0 ? ActiveSide::kLower : ActiveSide::kUpper;
    }
  }
  // 1/2 x'Hx + f'x with H x from the lower triangle of H (also used by the dual residual).
  w_.noalias() = p.H.selfadjointView<Eigen::Lower>() * x_;
  result_.objective = 0.5 * x_.dot(w_) + p.f.dot(x_) + p.objective_constant;
  bool finite = allFinite(x_) && std::isfinite(result_.objective);
  for (int k = 0; k < q_; ++k) finite = finite && std::isfinite(u_[k]);
  if (status != QpStatus::kSolved) scan_move_ = -1.0;  // the last scan may not be at x
  computeResiduals();
  if (status == QpStatus::kSolved) {
    // Converged: classified by the residuals (NaN residuals fail every test).
    const double pr = result_.primal_residual / settings_.primal_tolerance;
    const double du = result_.dual_residual / settings_.stationarity_tolerance;
    const double worst = std::max(pr, du);
    if (!finite || !(pr == pr && du == du) || !(worst <= settings_.inaccurate_factor)) {
      status = QpStatus::kNumericalError;
    } else if (worst > 1.0) {
      status = QpStatus::kSolvedInaccurate;
    }
  }
  result_.status = status;
}

}  // namespace truckmpc::qp
