// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#include "mpc/detail/terminal_cost.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>

namespace truckmpc::mpc::detail {

namespace {
StateMatrix riccatiRight(const StateMatrix& A, const InputMatrix& B, const StateMatrix& Q,
                         const Eigen::Matrix2d& R, const StateMatrix& P) {
  const Eigen::Matrix<double, kNumInputs, kNumStates> BtPA = B.transpose() * P * A;
  const Eigen::Matrix2d S = R + B.transpose() * P * B;
  return Q + A.transpose() * P * A - BtPA.transpose() * S.inverse() * BtPA;
}
}  // namespace

bool solveDare(const StateMatrix& A, const InputMatrix& B, const State& q, const Input& r,
               StateMatrix& P) noexcept {
  if (!A.allFinite() || !B.allFinite() || !(r.array() > 0.0).all() || !(q.array() >= 0.0).all())
    return false;
  const StateMatrix Q = q.asDiagonal();
  const Eigen::Matrix2d R = r.asDiagonal();
  StateMatrix Ak = A;
  StateMatrix Gk = B * R.inverse() * B.transpose();
  StateMatrix Hk = Q;
  const StateMatrix I = StateMatrix::Identity();
  bool converged = false;
  for (int it = 0; it < 64 && !converged; ++it) {
    const Eigen::PartialPivLU<StateMatrix> lu(I + Gk * Hk);
    const StateMatrix WA = lu.solve(Ak);                       // (I + G H)^-1 A
    const StateMatrix WG = lu.solve(Gk);                       // (I + G H)^-1 G
    const StateMatrix H_next = Hk + Ak.transpose() * Hk * WA;  // H + A' H (I + G H)^-1 A
    const StateMatrix G_next = Gk + Ak * WG * Ak.transpose();  // G + A (I + G H)^-1 G A'
    const StateMatrix A_next = Ak * WA;                        // A (I + G H)^-1 A
    if (!H_next.allFinite() || !G_next.allFinite() || !A_next.allFinite()) return false;
    converged = (H_next - Hk).norm() <= 1e-13 * H_next.norm();
    Ak = A_next;
    Gk = 0.5 * (G_next + G_next.transpose());
    Hk = 0.5 * (H_next + H_next.transpose());
  }
  if (!converged) return false;
  const double residual = (riccatiRight(A, B, Q, R, Hk) - Hk).norm();
  if (!(residual <= 1e-8 * std::max(1.0, Hk.norm()))) return false;
  // The stabilising solution only: P positive semidefinite and A - B K stable (its 4096th power
  // below 1 in norm, by twelve squarings; a spectral radius below 1 - 1e-4 passes).
  if (Eigen::LLT<StateMatrix>(Hk + 1e-12 * std::max(1.0, Hk.norm()) * I).info() != Eigen::Success)
    return false;
  const Eigen::Matrix2d S = R + B.transpose() * Hk * B;
  StateMatrix M = A - B * (S.inverse() * (B.transpose() * Hk * A));
  for (int i = 0; i < 12; ++i) M = (M * M).eval();
  if (!(M.norm() < 1.0)) return false;
  P = Hk;
  return true;
}

void TerminalCost::init() {
  const auto n = static_cast<std::size_t>(std::lround(kMaxSpeedMps / kBinMps)) + 1;
  bins_.assign(n, StateMatrix::Zero());
  status_.assign(n, 0);
}

bool TerminalCost::weight(const PredictionModel& model, const MpcSettings& s, const State& z_ref,
                          StateMatrix& P) noexcept {
  const double v = std::clamp(z_ref[kVx], kMinSpeedMps, kMaxSpeedMps);
  const auto bin = static_cast<std::size_t>(std::lround(v / kBinMps));
  if (bin >= status_.size()) return false;
  if (status_[bin] == 0) {
    State z = State::Zero();
    z[kVx] = static_cast<double>(bin) * kBinMps;
    Linearisation lin;
    model.linearise(z, Input::Zero(), s.dt_s, lin);
    status_[bin] = solveDare(lin.A_d, lin.B_d, s.q_diag, s.r_diag, bins_[bin]) ? 1 : -1;
  }
  if (status_[bin] < 0) return false;
  const double c = std::cos(z_ref[kPsi]), sn = std::sin(z_ref[kPsi]);
  StateMatrix T = StateMatrix::Identity();
  T(0, 0) = c;
  T(0, 1) = sn;
  T(1, 0) = -sn;
  T(1, 1) = c;
  P.noalias() = T.transpose() * bins_[bin] * T;
  return true;
}

}  // namespace truckmpc::mpc::detail
