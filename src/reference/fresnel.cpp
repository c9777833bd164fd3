// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#include "detail/fresnel.hpp"

#include <array>
#include <cmath>
#include <complex>
#include <mutex>

#include "truckmpc/common/types.hpp"

namespace truckmpc::reference::detail {

namespace {

constexpr double kEps = 1e-16;

// Power series: C + iS = sum_k (i pi/2)^k x^(4k+1)... written as the sum over n of
// (i pi x^2 / 2)^n / n! * x / (2n + 1); even n feed C, odd n feed S.
Fresnel series(double x) {
  const double t = 0.5 * kPi * x * x;
  double term = x;  // (pi x^2 / 2)^n / n! * x, with the sign of i^n folded in below
  double c = 0.0, s = 0.0;
  for (int n = 0; n < 100; ++n) {
    const double contribution = term / (2 * n + 1);
    switch (n % 4) {
      case 0:
        c += contribution;
        break;
      case 1:
        s += contribution;
        break;
      case 2:
        c -= contribution;
        break;
      default:
        s -= contribution;
        break;
    }
    if (std::abs(contribution) < kEps * (std::abs(c) + std::abs(s))) break;
    term *= t / (n + 1);
  }
  return {c, s};
}

// The continued fraction of erfc for x >= 1.5 (modified Lentz).
Fresnel continuedFraction(double x) {
  using Cx = std::complex<double>;
  const double pix2 = kPi * x * x;
  constexpr double kTiny = 1e-300;
  Cx b(1.0, -pix2);
  Cx cc = 1.0 / kTiny;
  Cx d = 1.0 / b;
  Cx h = d;
  double n = -1.0;
  for (int k = 2; k < 1000; ++k) {
    n += 2.0;
    const double a = -n * (n + 1.0);
    b += 4.0;
    d = 1.0 / (a * d + b);
    cc = b + a / cc;
    const Cx del = cc * d;
    h *= del;
    if (std::abs(del.real() - 1.0) + std::abs(del.imag()) < kEps) break;
  }
  h *= Cx(x, -x);
  const Cx cs = Cx(0.5, 0.5) * (1.0 - Cx(std::cos(0.5 * pix2), std::sin(0.5 * pix2)) * h);
  return {cs.real(), cs.imag()};
}

}  // namespace

Fresnel fresnel(double x) noexcept {
  const double ax = std::abs(x);
  if (!std::isfinite(ax)) {
    return std::isnan(x) ? Fresnel{x, x} : Fresnel{std::copysign(0.5, x), std::copysign(0.5, x)};
  }
  Fresnel f = ax < 1.5 ? series(ax) : continuedFraction(ax);
  if (x < 0.0) f = {-f.c, -f.s};  // C and S are odd
  return f;
}

const GaussRule& gaussLegendre(int n) {
  static std::array<GaussRule, 65> rules;
  static std::array<std::once_flag, 65> once;
  n = n < 1 ? 1 : (n > 64 ? 64 : n);
  std::call_once(once[n], [n]() {
    GaussRule& r = rules[n];
    r.x.resize(n);
    r.w.resize(n);
    for (int i = 0; i < n; ++i) {
      double z = std::cos(kPi * (i + 0.75) / (n + 0.5));  // Tricomi's first guess
      double dp = 1.0;
      for (int it = 0; it < 100; ++it) {
        double p0 = 1.0, p1 = z;
        for (int k = 2; k <= n; ++k) {
          const double p2 = ((2.0 * k - 1.0) * z * p1 - (k - 1.0) * p0) / k;
          p0 = p1;
          p1 = p2;
        }
        const double pn = n == 1 ? z : p1;
        dp = n * (z * pn - p0) / (z * z - 1.0);
        const double dz = pn / dp;
        z -= dz;
        if (std::abs(dz) < 1e-16) break;
      }
      r.x[i] = z;
      r.w[i] = 2.0 / ((1.0 - z * z) * dp * dp);
    }
  });
  return rules[n];
}

}  // namespace truckmpc::reference::detail
