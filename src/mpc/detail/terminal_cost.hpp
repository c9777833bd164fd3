// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#pragma once
// The Riccati terminal cost (MpcSettings::riccati_terminal_cost, docs/controller.md "Terminal
// cost"): the stabilising solution of the discrete algebraic Riccati equation of the prediction
// model linearised at straight driving, per speed bin, cached.

#include <cstdint>
#include <vector>

#include "truckmpc/mpc/mpc_controller.hpp"
#include "truckmpc/mpc/prediction_model.hpp"

namespace truckmpc::mpc::detail {

/// P = Q + A'PA - A'PB (R + B'PB)^-1 B'PA with Q = diag(q), R = diag(r) > 0, by the
/// structure-preserving doubling algorithm (E. K.-W. Chu, H.-Y. Fan, W.-W. Lin, C.-S. Wang,
/// "Structure-preserving algorithms for periodic discrete-time algebraic Riccati equations",
/// Int. J. Control 77(8), 2004; the doubling of B. D. O. Anderson, 1978): quadratic convergence,
/// fixed-size matrices, no allocation. Returns false (P untouched) when it does not converge in
/// 64 doublings, the Riccati residual of the result exceeds 1e-8 relative to |P|, or the result
/// is not the stabilising solution (P not positive semidefinite, or A - BK not stable).
bool solveDare(const StateMatrix& A, const InputMatrix& B, const State& q, const Input& r,
               StateMatrix& P) noexcept;

/// The terminal weights by speed: bins of 0.1 m/s from 1 m/s (below: 1 m/s, where the tyre
/// model's 1/v_x is still tame) to 60 m/s, each solved on first use.
class TerminalCost {
 public:
  static constexpr double kBinMps = 0.1;
  static constexpr double kMinSpeedMps = 1.0;
  static constexpr double kMaxSpeedMps = 60.0;
  /// Sizes the cache (allocates).
  void init();
  /// The weight on z~_H at the terminal reference z_ref (its speed and heading) into P: the bin's
  /// P0 (heading 0) turned to the heading, P = T' P0 T, T = blkdiag(R(-psi), I). false when the
  /// bin's DARE failed (the caller then uses diag(qf_diag)). Never allocates.
  bool weight(const PredictionModel& model, const MpcSettings& s, const State& z_ref,
              StateMatrix& P) noexcept;

 private:
  std::vector<StateMatrix> bins_;
  std::vector<std::int8_t> status_;  // 0: not solved yet, 1: solved, -1: failed
};

}  // namespace truckmpc::mpc::detail
