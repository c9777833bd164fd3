// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#pragma once
// The state of a QpSolver (its pimpl): the dimensions and settings, the cached factors of H and
// of the working set, the scaled bounds and every scratch vector, all sized once by the
// constructor (solve() never allocates), and the stages of a solve (qp_solver.cpp).

#include <Eigen/Core>

#include <chrono>
#include <cstdint>
#include <vector>

#include "truckmpc/qp/qp_solver.hpp"

namespace truckmpc::qp {

struct QpSolver::Workspace {
  Workspace(int n, int n_eq, int n_ineq, const QpSettings& settings);

  const QpResult& run(const QpProblem& problem, const WorkingSet* warm, unsigned changed) noexcept;
  bool dataChanged(const QpProblem& problem, unsigned changed) const noexcept;
  void storeChecksums(const QpProblem& problem) noexcept;
  bool timeUp() const noexcept;
  QpStatus proximalIterations(int& iterations) noexcept;
  bool unboundedDirection() noexcept;
  void computeResiduals() noexcept;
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
  double metricInverse(int k) noexcept;
  void metricOfViolatedRows(const double* score) noexcept;
  int mostViolatedInMetric(const double* score) noexcept;
  QpStatus dualIterations(int& iterations) noexcept;
  bool sameWorkingSet(const WorkingSet& warm) const noexcept;
  int firstNonzeroOfRow(const QpProblem& p, int i) const noexcept;
  bool equalitiesConsistent() const noexcept;
  void finish(QpStatus status, const QpProblem& problem) noexcept;
  void finishWithoutSolve(QpStatus status) noexcept;

  int n_, n_eq_, n_ineq_;
  QpSettings settings_;
  int max_iterations_ = 0;  // the cap in effect (settings_.max_iterations or its automatic value)
  bool check_unchanged_ = false;
  QpResult result_;

  const QpProblem* problem_ = nullptr;  // the problem being solved (valid during a solve only)
  bool proximal_ = false;               // H singular: proximal-point iterations on H + rho I
  double rho_ = 0.0;
  double h_scale_ = 1.0;                              // max(1, max_i |H_ii|)
  std::uint64_t h_checksum_ = 0, c_checksum_ = 0;     // of the data behind the cached factors
  std::chrono::steady_clock::time_point deadline_{};  // of the running solve, if time-limited
  bool has_deadline_ = false;
  double scan_move_ = 0.0;     // ||x - x at the last violation scan||_2 when the iterations end
  double scan_raw_ = 0.0;      // largest violation of any row or bound at the last scan (unscaled)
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
  Eigen::VectorXd metric_inv_;   // 1 / ||L^{-1} n|| per row and bound, +inf if not yet computed
  Eigen::VectorXd metric_y_;     // scratch of metricInverse
  Eigen::VectorXd metric_rows_;  // scratch of metricOfViolatedRows
  Eigen::VectorXd ones_;         // n ones: the "row scale" of the bounds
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
