// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#pragma once

/// @file
/// Burckhardt tyre friction and the combined-slip tyre forces of the four-wheel plant
/// (thesis eq. 2.22, 2.28, 2.29; Kiencke & Nielsen 2005, section 7.2).

#include <cmath>

#include "truckmpc/vehicle/vehicle_params.hpp"

namespace truckmpc::vehicle {

/// Resultant slip above which mu is held constant [-]. Burckhardt's fit covers s_Res in [0, 1];
/// with a wheel sliding sideways (cos(alpha) -> 0) the Kiencke-Nielsen slips can exceed 1, where
/// the fit would turn negative (c3 s > c1) and reverse the force.
inline constexpr double kBurckhardtMaxSlip = 1.0;

/// mu(s) = c1 (1 - exp(-c2 s)) - c3 s (thesis eq. 2.29), for s >= 0 [-].
inline double burckhardtMu(const BurckhardtParams& c, double s) noexcept {
  return c.c1 * (1.0 - std::exp(-c.c2 * s)) - c.c3 * s;
}

/// d mu / d s at s = 0: c1 c2 - c3 [-]. Times the wheel load it is the tyre's small-slip stiffness.
inline double burckhardtSlopeAtZero(const BurckhardtParams& c) noexcept {
  return c.c1 * c.c2 - c.c3;
}

/// Slip of the friction peak, ln(c1 c2 / c3) / c2 [-] (where d mu / d s = 0); +inf when c3 = 0.
inline double burckhardtPeakSlip(const BurckhardtParams& c) noexcept {
  return c.c3 > 0.0 ? std::log(c.c1 * c.c2 / c.c3) / c.c2 : INFINITY;
}

/// mu, mu/s and d mu/d s at one resultant slip, from a single transcendental call.
struct BurckhardtEval {
  double mu = 0.0;         ///< mu(s) [-]
  double mu_over_s = 0.0;  ///< mu(s)/s, finite at s = 0 (limit c1 c2 - c3) [-]
  double dmu_ds = 0.0;     ///< d mu / d s [-]; 0 above kBurckhardtMaxSlip
};

/// Evaluates eq. 2.29 at s >= 0, holding mu at mu(kBurckhardtMaxSlip) beyond it.
inline BurckhardtEval burckhardtEvaluate(const BurckhardtParams& c, double s) noexcept {
  BurckhardtEval e;
  const bool capped = s > kBurckhardtMaxSlip;
  const double sc = capped ? kBurckhardtMaxSlip : s;
  const double em1 = std::expm1(-c.c2 * sc);  // exp(-c2 s) - 1, accurate at small s
  e.mu = -c.c1 * em1 - c.c3 * sc;
  if (s > 1e-12) {
    e.mu_over_s = e.mu / s;
  } else {
    e.mu_over_s = c.c1 * c.c2 * (1.0 - 0.5 * c.c2 * s) - c.c3;  // Taylor, cancellation-free
  }
  e.dmu_ds = capped ? 0.0 : c.c1 * c.c2 * (1.0 + em1) - c.c3;
  return e;
}

/// Tyre force of one wheel in the wheel frame (x along the wheel's heading, y to its left).
struct TyreForce {
  double longitudinal_n = 0.0;  ///< F_l [N] (eq. 2.22a)
  double lateral_n = 0.0;       ///< F_c [N] (eq. 2.22b)
  double mu = 0.0;              ///< friction coefficient used [-] (eq. 2.29)
  double resultant_slip = 0.0;  ///< s_Res (eq. 2.28) [-]
};

/// Combined-slip force from the slip vector expressed in the wheel frame,
/// sigma = (v_R - v_w cos(alpha), v_w sin(alpha)) / max(v_w, v_R cos(alpha)): the force is
/// mu(|sigma|) F_z sigma / |sigma|, i.e. parallel to the slip (sliding) velocity of the contact
/// patch. This is eq. 2.22 with the rotation by alpha already applied: the Kiencke-Nielsen slips
/// (s_L, s_s) live in the frame of the ground velocity v_w, and
/// sigma = (s_L cos(alpha) + s_s sin(alpha), s_s cos(alpha) - s_L sin(alpha)).
inline TyreForce combinedSlipForce(const BurckhardtParams& c, double sigma_long, double sigma_lat,
                                   double normal_force_n) noexcept {
  TyreForce f;
  f.resultant_slip = std::sqrt(sigma_long * sigma_long + sigma_lat * sigma_lat);
  const BurckhardtEval e = burckhardtEvaluate(c, f.resultant_slip);
  f.mu = e.mu;
  f.longitudinal_n = e.mu_over_s * sigma_long * normal_force_n;
  f.lateral_n = e.mu_over_s * sigma_lat * normal_force_n;
  return f;
}

/// Eq. 2.22 written literally, from the Kiencke-Nielsen slips s_L (eq. 2.24) and s_s (section
/// 2.3.3) and the slip angle alpha [rad] (wheel heading minus ground-velocity direction).
/// Reference form for tests; the plant uses combinedSlipForce().
inline TyreForce combinedSlipForceKn(const BurckhardtParams& c, double s_long, double s_lat,
                                     double alpha_rad, double normal_force_n) noexcept {
  TyreForce f;
  f.resultant_slip = std::sqrt(s_long * s_long + s_lat * s_lat);
  f.mu = burckhardtMu(c, f.resultant_slip);
  if (f.resultant_slip <= 0.0) return f;
  const double ca = std::cos(alpha_rad), sa = std::sin(alpha_rad);
  const double k = f.mu * normal_force_n / f.resultant_slip;
  f.longitudinal_n = k * (s_long * ca + s_lat * sa);
  f.lateral_n = k * (s_lat * ca - s_long * sa);
  return f;
}

}  // namespace truckmpc::vehicle
