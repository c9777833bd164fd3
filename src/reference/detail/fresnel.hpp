// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#pragma once

// Fresnel integrals and Gauss-Legendre rules for the OpenDRIVE plan view.

#include <vector>

namespace truckmpc::reference::detail {

/// C(x) = int_0^x cos(pi t^2 / 2) dt and S(x) = int_0^x sin(pi t^2 / 2) dt (Abramowitz & Stegun
/// 7.3.1-2). |x| < 1.5: the power series (A&S 7.3.11-12) summed to machine precision; |x| >= 1.5:
/// C + iS = (1 + i)/2 [1 - erfc(z)] with z = sqrt(pi)/2 (1 - i) x, erfc by its continued
/// fraction (A&S 7.1.14) evaluated with the modified Lentz method (Press et al., Numerical
/// Recipes 3rd ed. section 6.8). Absolute error about 1e-15 for |x| up to 1e3.
struct Fresnel {
  double c = 0.0;
  double s = 0.0;
};
Fresnel fresnel(double x) noexcept;

/// The n-point Gauss-Legendre rule on [-1, 1] (Golub-Welsch by Newton on P_n), n in [1, 64].
struct GaussRule {
  std::vector<double> x, w;
};
const GaussRule& gaussLegendre(int n);

}  // namespace truckmpc::reference::detail
