// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#pragma once
// The measurement update shared by the EKFs of truckmpc/sim/estimator.hpp: the chi-square gate
// on the normalised innovation squared and the Joseph-form covariance update (Bar-Shalom, Li &
// Kirubarajan 2001, sections 5.2 and 5.4), the reset after too many rejections in a row, and
// the GNSS position and heading updates of both filters. Fixed-size Eigen: allocates nothing,
// never throws.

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
/// (-pi, pi] after the update. Counts the outcome in stats and consecutive_rejections (a failed
/// Cholesky factorisation of the innovation covariance too); the NIS of an update that passes the
/// factorisation goes into last_nis.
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
  if (llt.info() != Eigen::Success) {  // a covariance no longer positive: only a reset helps
    ++stats.rejected;
    ++consecutive_rejections;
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

/// One sensor of a filter: its gate, the rejections in a row after which the filter trusts it
/// again, and the filter's counters for it.
struct SensorChannel {
  double gate;                  ///< chi-square quantile of the NIS [-]
  int max_rejections;           ///< EkfSettings::max_consecutive_rejections [-]
  InnovationStats& stats;       ///< the sensor's innovation statistics
  int& consecutive_rejections;  ///< the sensor's rejections in a row so far [-]
  double& last_nis;             ///< the filter's last NIS (shared by its sensors) [-]
};

/// kalmanUpdate on the sensor c; once c has been rejected max_rejections times in a row the
/// filter trusts it again: reset() takes the state from the measurement, the run of rejections
/// starts anew and the reset is counted (returns kReset).
template <int N, int M, class Reset>
UpdateOutcome gatedUpdate(Eigen::Matrix<double, N, 1>& x, Eigen::Matrix<double, N, N>& p,
                          const Eigen::Matrix<double, M, 1>& nu,
                          const Eigen::Matrix<double, M, N>& h,
                          const Eigen::Matrix<double, M, M>& r, int psi_index,
                          const SensorChannel& c, Reset&& reset) noexcept {
  const UpdateOutcome o = kalmanUpdate<N, M>(x, p, nu, h, r, c.gate, psi_index, c.stats,
                                             c.consecutive_rejections, c.last_nis);
  if (o != UpdateOutcome::kRejected || c.consecutive_rejections < c.max_rejections) return o;
  reset();
  c.consecutive_rejections = 0;
  ++c.stats.resets;
  return UpdateOutcome::kReset;
}

/// Drops the correlations of state component i with the others and gives it the variance var.
template <int N>
void resetComponent(Eigen::Matrix<double, N, N>& p, int i, double var) noexcept {
  p.row(i).setZero();
  p.col(i).setZero();
  p(i, i) = var;
}

/// The GNSS position update z = [X, Y] (noise std_m per axis) of a state with X, Y and the
/// heading at kX, kY, kPsi. A non-finite fix is skipped; a reset takes the position from the
/// fix, its correlations with the other states dropped.
template <int kX, int kY, int kPsi, int N>
UpdateOutcome positionUpdate(Eigen::Matrix<double, N, 1>& x, Eigen::Matrix<double, N, N>& p,
                             double x_m, double y_m, double std_m,
                             const SensorChannel& c) noexcept {
  if (!std::isfinite(x_m) || !std::isfinite(y_m)) {
    ++c.stats.skipped_nonfinite;
    return UpdateOutcome::kSkippedNonFinite;
  }
  const Eigen::Vector2d nu(x_m - x[kX], y_m - x[kY]);
  Eigen::Matrix<double, 2, N> h = Eigen::Matrix<double, 2, N>::Zero();
  h(0, kX) = 1.0;
  h(1, kY) = 1.0;
  const double var = std_m * std_m;
  const Eigen::Matrix2d r = var * Eigen::Matrix2d::Identity();
  return gatedUpdate<N, 2>(x, p, nu, h, r, kPsi, c, [&] {
    x[kX] = x_m;
    x[kY] = y_m;
    resetComponent<N>(p, kX, var);
    resetComponent<N>(p, kY, var);
  });
}

/// The GNSS heading update z = psi (noise std_rad) of a state with the heading at kPsi; the
/// innovation is wrapped to (-pi, pi]. Skipped when the heading is non-finite or std_rad is not
/// positive (no heading sensor); a reset takes the heading from the measurement, its
/// correlations with the other states dropped.
template <int kPsi, int N>
UpdateOutcome headingUpdate(Eigen::Matrix<double, N, 1>& x, Eigen::Matrix<double, N, N>& p,
                            double heading_rad, double std_rad, const SensorChannel& c) noexcept {
  if (!std::isfinite(heading_rad) || !(std_rad > 0.0)) {
    ++c.stats.skipped_nonfinite;
    return UpdateOutcome::kSkippedNonFinite;
  }
  Eigen::Matrix<double, 1, 1> nu;
  nu[0] = wrapAngle(heading_rad - x[kPsi]);
  Eigen::Matrix<double, 1, N> h = Eigen::Matrix<double, 1, N>::Zero();
  h(0, kPsi) = 1.0;
  Eigen::Matrix<double, 1, 1> r;
  r(0, 0) = std_rad * std_rad;
  return gatedUpdate<N, 1>(x, p, nu, h, r, kPsi, c, [&] {
    x[kPsi] = wrapAngle(heading_rad);
    resetComponent<N>(p, kPsi, r(0, 0));
  });
}

}  // namespace truckmpc::sim::detail
