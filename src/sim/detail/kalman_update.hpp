// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#pragma once
// The measurement update shared by the EKFs of truckmpc/sim/estimator.hpp: the chi-square gate
// on the normalised innovation squared and the Joseph-form covariance update (Bar-Shalom, Li &
// Kirubarajan 2001, sections 5.2 and 5.4). Fixed-size Eigen: allocates nothing, never throws.

#include <cmath>

#include <Eigen/Dense>

#include "truckmpc/common/types.hpp"
#include "truckmpc/sim/estimator.hpp"

namespace truckmpc::sim::detail {

/// The chi-square quantile of probability p for 1 degree of freedom: x with
/// erf(sqrt(x / 2)) = p, by bisection (the distribution function is monotone).
inline double chiSquare1Quantile(double p) {
  double lo = 0.0, hi = 100.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (std::erf(std::sqrt(0.5 * mid)) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

/// The chi-square quantile of probability p for 2 degrees of freedom: F(x) = 1 - exp(-x / 2).
inline double chiSquare2Quantile(double p) {
  return -2.0 * std::log(1.0 - p);
}

/// One gated update of the mean x and covariance p with the innovation nu = z - h(x), its
/// Jacobian h and noise covariance r. The state component psi_index (a heading) is wrapped to
/// (-pi, pi] after the update. Counts the outcome in stats and consecutive_rejections; the NIS
/// of an update that passes the Cholesky factorisation goes into last_nis.
template <int N, int M>
UpdateOutcome kalmanUpdate(Eigen::Matrix<double, N, 1>& x, Eigen::Matrix<double, N, N>& p,
                           const Eigen::Matrix<double, M, 1>& nu,
                           const Eigen::Matrix<double, M, N>& h,
                           const Eigen::Matrix<double, M, M>& r, double gate, int psi_index,
                           InnovationStats& stats, int& consecutive_rejections,
                           double& last_nis) noexcept {
  using Matrix = Eigen::Matrix<double, N, N>;
  const Eigen::Matrix<double, M, M> s = h * p * h.transpose() + r;
  const Eigen::LLT<Eigen::Matrix<double, M, M>> llt(s);
  if (llt.info() != Eigen::Success) {
    ++stats.rejected;
    return UpdateOutcome::kRejected;
  }
  const double nis = nu.dot(llt.solve(nu));
  last_nis = nis;
  if (!(nis <= gate)) {
    ++stats.rejected;
    ++consecutive_rejections;
    return UpdateOutcome::kRejected;
  }
  consecutive_rejections = 0;
  const Eigen::Matrix<double, N, M> k = (llt.solve(h * p)).transpose();
  x += k * nu;
  x[psi_index] = wrapAngle(x[psi_index]);
  const Matrix ikh = Matrix::Identity() - k * h;
  p = ikh * p * ikh.transpose() + k * r * k.transpose();  // Joseph form
  p = 0.5 * (p + p.transpose());
  ++stats.accepted;
  stats.nis_sum += nis;
  for (int i = 0; i < M; ++i) {
    stats.sum[i] += nu[i];
    stats.sum_sq[i] += nu[i] * nu[i];
  }
  return UpdateOutcome::kAccepted;
}

}  // namespace truckmpc::sim::detail
