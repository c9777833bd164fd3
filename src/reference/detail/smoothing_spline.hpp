// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#pragma once

// Cubic smoothing spline of planar points (Reinsch 1967; Green & Silverman 1994, ch. 2).

#include <Eigen/Core>

#include <vector>

namespace truckmpc::reference::detail {

/// The natural cubic spline g(u) through the knots u_i with values g_i and second derivatives
/// gamma_i (gamma_0 = gamma_n = 0), for both coordinates.
struct PlanarSpline {
  std::vector<double> u;
  std::vector<Eigen::Vector2d> g;
  std::vector<Eigen::Vector2d> gamma;
};

/// Minimises sum_i |p_i - g(u_i)|^2 + alpha int |g''|^2 du over natural cubic splines g with
/// knots u (strictly increasing). alpha = 0 interpolates.
PlanarSpline smoothingSpline(const std::vector<double>& u, const std::vector<Eigen::Vector2d>& p,
                             double alpha);

/// The spline with the alpha for which the mean of |p_i - g(u_i)|^2 over the knots
/// [first, last] equals `target_ms` [m^2] (Reinsch's discrepancy rule), by bisection on
/// log(alpha). Returns the interpolating spline when target_ms <= 0, the stiffest one considered
/// when even that fits better than the target. last < 0 means the last knot.
PlanarSpline smoothingSplineForResidual(const std::vector<double>& u,
                                        const std::vector<Eigen::Vector2d>& p, double target_ms,
                                        int first = 0, int last = -1);

}  // namespace truckmpc::reference::detail
