// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#include "detail/smoothing_spline.hpp"

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>

#include <cmath>
#include <stdexcept>

namespace truckmpc::reference::detail {

namespace {

using Sparse = Eigen::SparseMatrix<double>;

// Q (n x n-2) and R (n-2 x n-2) of Green & Silverman (1994) section 2.1.2, for knots u.
void bandMatrices(const std::vector<double>& u, Sparse& Q, Sparse& R) {
  const int n = static_cast<int>(u.size()), m = n - 2;
  std::vector<Eigen::Triplet<double>> q, r;
  q.reserve(3 * m);
  r.reserve(3 * m);
  for (int k = 0; k < m; ++k) {
    const int j = k + 1;  // interior knot
    const double h0 = u[j] - u[j - 1], h1 = u[j + 1] - u[j];
    q.emplace_back(j - 1, k, 1.0 / h0);
    q.emplace_back(j, k, -1.0 / h0 - 1.0 / h1);
    q.emplace_back(j + 1, k, 1.0 / h1);
    r.emplace_back(k, k, (h0 + h1) / 3.0);
    if (k + 1 < m) {
      r.emplace_back(k, k + 1, h1 / 6.0);
      r.emplace_back(k + 1, k, h1 / 6.0);
    }
  }
  Q.resize(n, m);
  Q.setFromTriplets(q.begin(), q.end());
  R.resize(m, m);
  R.setFromTriplets(r.begin(), r.end());
}

double meanSquaredResidual(const PlanarSpline& s, const std::vector<Eigen::Vector2d>& p, int first,
                           int last) {
  double sum = 0.0;
  for (int i = first; i <= last; ++i) sum += (p[i] - s.g[i]).squaredNorm();
  return sum / static_cast<double>(last - first + 1);
}

}  // namespace

PlanarSpline smoothingSpline(const std::vector<double>& u, const std::vector<Eigen::Vector2d>& p,
                             double alpha) {
  const int n = static_cast<int>(u.size());
  if (n < 2 || p.size() != u.size()) throw std::invalid_argument("smoothingSpline: bad sizes");
  PlanarSpline out;
  out.u = u;
  out.g = p;
  out.gamma.assign(n, Eigen::Vector2d::Zero());
  if (n == 2) return out;
  Sparse Q, R;
  bandMatrices(u, Q, R);
  // Reinsch: (R + alpha Q^T Q) gamma = Q^T Y, g = Y - alpha Q gamma.
  const Sparse M = R + alpha * Sparse(Q.transpose() * Q);
  Eigen::SimplicialLDLT<Sparse> ldlt(M);
  if (ldlt.info() != Eigen::Success)
    throw std::invalid_argument("smoothingSpline: singular system");
  Eigen::MatrixX2d Y(n, 2);
  for (int i = 0; i < n; ++i) Y.row(i) = p[i].transpose();
  const Eigen::MatrixX2d rhs = Q.transpose() * Y;
  const Eigen::MatrixX2d gamma = ldlt.solve(rhs);
  const Eigen::MatrixX2d g = Y - alpha * (Q * gamma);
  for (int i = 0; i < n; ++i) out.g[i] = g.row(i).transpose();
  for (int k = 0; k < n - 2; ++k) out.gamma[k + 1] = gamma.row(k).transpose();
  return out;
}

PlanarSpline smoothingSplineForResidual(const std::vector<double>& u,
                                        const std::vector<Eigen::Vector2d>& p, double target_ms,
                                        int first, int last) {
  if (!(target_ms > 0.0) || u.size() < 3) return smoothingSpline(u, p, 0.0);
  if (last < 0) last = static_cast<int>(u.size()) - 1;
  if (first < 0 || first > last || last >= static_cast<int>(u.size())) {
    throw std::invalid_argument("smoothingSplineForResidual: bad knot range");
  }
  // alpha has units m^3; bracket it between a tiny fraction of the mean spacing cubed and a large
  // multiple of the total span cubed, then bisect on log(alpha): the residual grows with alpha.
  const double span = u.back() - u.front();
  const double h = span / static_cast<double>(u.size() - 1);
  double lo = std::log(1e-6 * h * h * h), hi = std::log(1e3 * span * span * span);
  PlanarSpline best = smoothingSpline(u, p, std::exp(hi));
  if (meanSquaredResidual(best, p, first, last) <= target_ms) return best;
  best = smoothingSpline(u, p, std::exp(lo));
  for (int it = 0; it < 100 && hi - lo > 1e-6; ++it) {
    const double mid = 0.5 * (lo + hi);
    PlanarSpline s = smoothingSpline(u, p, std::exp(mid));
    const double r = meanSquaredResidual(s, p, first, last);
    if (std::abs(r - target_ms) < 1e-4 * target_ms) return s;
    if (r > target_ms) {
      hi = mid;
    } else {
      lo = mid;
      best = std::move(s);
    }
  }
  return best;
}

}  // namespace truckmpc::reference::detail
