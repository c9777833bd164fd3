// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// The definitions of the kernels declared in qp_kernels.hpp. No include guard: a translation
// unit includes this file once per variant, after defining
//   TRUCKMPC_QP_KERNEL_NAMESPACE  the namespace inside truckmpc::qp that receives the kernels
//                                 (detail for the library, see qp_kernels.cpp),
//   TRUCKMPC_QP_KERNEL_VECTOR     1 for the four-lane GCC/Clang vector extensions, 0 for the
//                                 portable scalar loops (a struct of four doubles in place of
//                                 the vector type, so that both add in the same order).
// tests/qp/test_qp_kernels.cpp includes it twice, under two namespaces, and compares the paths.
#if !defined(TRUCKMPC_QP_KERNEL_NAMESPACE) || !defined(TRUCKMPC_QP_KERNEL_VECTOR)
#error "define TRUCKMPC_QP_KERNEL_NAMESPACE and TRUCKMPC_QP_KERNEL_VECTOR before including"
#endif
#if TRUCKMPC_QP_KERNEL_VECTOR && !defined(__GNUC__)
#error "TRUCKMPC_QP_KERNEL_VECTOR needs the GCC/Clang vector extensions"
#endif

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "qp/detail/qp_kernels.hpp"

namespace truckmpc::qp::TRUCKMPC_QP_KERNEL_NAMESPACE {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}  // namespace

// The hot loops are compiled twice, for AVX2 and for the baseline ISA, and dispatched at load
// time (GCC function multi-versioning): faster on current CPUs without -march flags that would
// tie the binary to the build machine.
#ifndef TRUCKMPC_QP_ALWAYS_INLINE
#if defined(__GNUC__)
#define TRUCKMPC_QP_ALWAYS_INLINE __attribute__((always_inline)) inline
#else
#define TRUCKMPC_QP_ALWAYS_INLINE inline
#endif
#endif
#ifndef TRUCKMPC_QP_MULTIVERSION
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__)
#define TRUCKMPC_QP_MULTIVERSION __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define TRUCKMPC_QP_MULTIVERSION
#endif
#endif

// y = A x for a column-major rows x cols matrix, four columns per sweep.
TRUCKMPC_QP_MULTIVERSION
void gemvColumnMajor(const double* a, int rows, int cols, const double* x,
                     double* __restrict y) noexcept {
  for (int i = 0; i < rows; ++i) y[i] = 0.0;
  const auto ld = static_cast<std::ptrdiff_t>(rows);
  int j = 0;
  for (; j + 4 <= cols; j += 4) {
    const double* __restrict c0 = a + j * ld;
    const double* __restrict c1 = c0 + ld;
    const double* __restrict c2 = c1 + ld;
    const double* __restrict c3 = c2 + ld;
    const double x0 = x[j], x1 = x[j + 1], x2 = x[j + 2], x3 = x[j + 3];
    for (int i = 0; i < rows; ++i) y[i] += (c0[i] * x0 + c1[i] * x1) + (c2[i] * x2 + c3[i] * x3);
  }
  for (; j < cols; ++j) {
    const double* __restrict c0 = a + j * ld;
    const double x0 = x[j];
    for (int i = 0; i < rows; ++i) y[i] += c0[i] * x0;
  }
}

// y = A x for a column-major rows x cols matrix (leading dimension rows), skipping the columns
// whose x entry is zero (the Householder vectors of bound constraints are mostly zeros).
TRUCKMPC_QP_MULTIVERSION
void gemvSparseX(const double* a, int rows, int cols, const double* x,
                 double* __restrict y) noexcept {
  for (int i = 0; i < rows; ++i) y[i] = 0.0;
  const auto ld = static_cast<std::ptrdiff_t>(rows);
  for (int j = 0; j < cols; ++j) {
    const double xj = x[j];
    if (xj == 0.0) continue;
    const double* __restrict c = a + j * ld;
    for (int i = 0; i < rows; ++i) y[i] += c[i] * xj;
  }
}

// y = A' x for a column-major matrix with leading dimension ld, when x is nonzero only on the
// index runs [start[r], start[r] + len[r]): one short dot product per run and column (the rows
// of condensed MPC problems are sparse: an input-rate row has two nonzeros).
TRUCKMPC_QP_MULTIVERSION
void gemvTransposedRuns(const double* a, int ld, int cols, const double* __restrict x,
                        const int* start, const int* len, int runs, double* __restrict y) noexcept {
  for (int j = 0; j < cols; ++j) {
    const double* __restrict c = a + static_cast<std::ptrdiff_t>(j) * ld;
    double s = 0.0;
    for (int r = 0; r < runs; ++r) {
      const int b = start[r], e = b + len[r];
      for (int i = b; i < e; ++i) s += c[i] * x[i];
    }
    y[j] = s;
  }
}

// A(:, c) -= v[c] w for the columns c of a column-major rows x cols matrix with v[c] != 0.
TRUCKMPC_QP_MULTIVERSION
void rankOneUpdate(double* a, int rows, int cols, const double* v,
                   const double* __restrict w) noexcept {
  const auto ld = static_cast<std::ptrdiff_t>(rows);
  for (int c = 0; c < cols; ++c) {
    const double vc = v[c];
    if (vc == 0.0) continue;
    double* __restrict col = a + c * ld;
    for (int k = 0; k < rows; ++k) col[k] -= vc * w[k];
  }
}

namespace {

// Four doubles, for the register-blocked kernels (GCC/Clang vector extension). Vec4u is the
// same type with the alignment of a double, so that any double* can be read and written through
// it. Loads and stores are macros: a function returning a 32-byte vector would draw -Wpsabi in
// the baseline clone.
// The scalar path emulates the four lanes with a struct of four doubles and the same
// operators, so that both paths add in the same order; TRUCKMPC_MAX4 is the lane-wise max
// (x > y ? x : y per lane).
#if TRUCKMPC_QP_KERNEL_VECTOR
typedef double Vec4 __attribute__((vector_size(32)));
typedef double Vec4u __attribute__((vector_size(32), aligned(8)));
#define TRUCKMPC_LOAD4(p) (*reinterpret_cast<const Vec4u*>(p))
#define TRUCKMPC_STORE4(p, v) (*reinterpret_cast<Vec4u*>(p) = (v))
#define TRUCKMPC_SPLAT4(a) (Vec4{(a), (a), (a), (a)})
#define TRUCKMPC_MAX4(x, y) ((x) > (y) ? (x) : (y))

// Always inlined: not inlined (at -O0), a call from the AVX2 clone would pass v in a register
// to this baseline-ISA function, which reads it from memory (the -Wpsabi change): garbage.
__attribute__((always_inline)) inline double sum4(const Vec4& v) noexcept {
  return (v[0] + v[1]) + (v[2] + v[3]);
}
#else
struct Vec4 {
  double v[4];
  double operator[](int i) const { return v[i]; }
  double& operator[](int i) { return v[i]; }
  Vec4& operator+=(const Vec4& o) {
    for (int i = 0; i < 4; ++i) v[i] += o.v[i];
    return *this;
  }
  friend Vec4 operator+(Vec4 a, const Vec4& b) { return a += b; }
  friend Vec4 operator-(Vec4 a, const Vec4& b) {
    for (int i = 0; i < 4; ++i) a.v[i] -= b.v[i];
    return a;
  }
  friend Vec4 operator*(Vec4 a, const Vec4& b) {
    for (int i = 0; i < 4; ++i) a.v[i] *= b.v[i];
    return a;
  }
  friend Vec4 operator*(Vec4 a, double b) {
    for (int i = 0; i < 4; ++i) a.v[i] *= b;
    return a;
  }
};
inline Vec4 load4(const double* p) {
  return Vec4{{p[0], p[1], p[2], p[3]}};
}
inline void store4(double* p, const Vec4& a) {
  for (int i = 0; i < 4; ++i) p[i] = a.v[i];
}
inline Vec4 max4(const Vec4& x, const Vec4& y) {
  Vec4 out;
  for (int i = 0; i < 4; ++i) out.v[i] = x.v[i] > y.v[i] ? x.v[i] : y.v[i];
  return out;
}
#define TRUCKMPC_LOAD4(p) load4(p)
#define TRUCKMPC_STORE4(p, a) store4((p), (a))
#define TRUCKMPC_SPLAT4(a) (Vec4{{(a), (a), (a), (a)}})
#define TRUCKMPC_MAX4(x, y) max4((x), (y))
inline double sum4(const Vec4& v) noexcept {
  return (v[0] + v[1]) + (v[2] + v[3]);
}
#endif
}  // namespace

// y = A' x for a column-major rows x cols matrix: one dot product per column, two columns at a
// time, each summed in four-lane partial sums (a plain loop would be a serial chain of adds).
TRUCKMPC_QP_MULTIVERSION
void gemvTransposed(const double* a, int rows, int cols, const double* __restrict x,
                    double* __restrict y) noexcept {
  const auto ld = static_cast<std::ptrdiff_t>(rows);
  const int rows4 = rows & ~3;
  int j = 0;
  for (; j + 2 <= cols; j += 2) {
    const double* __restrict c0 = a + j * ld;
    const double* __restrict c1 = c0 + ld;
    Vec4 s0 = TRUCKMPC_SPLAT4(0.0), s1 = s0;
    for (int i = 0; i < rows4; i += 4) {
      const Vec4 xv = TRUCKMPC_LOAD4(x + i);
      s0 += TRUCKMPC_LOAD4(c0 + i) * xv;
      s1 += TRUCKMPC_LOAD4(c1 + i) * xv;
    }
    double t0 = sum4(s0), t1 = sum4(s1);
    for (int i = rows4; i < rows; ++i) {
      t0 += c0[i] * x[i];
      t1 += c1[i] * x[i];
    }
    y[j] = t0;
    y[j + 1] = t1;
  }
  for (; j < cols; ++j) {
    const double* __restrict c0 = a + j * ld;
    Vec4 s0 = TRUCKMPC_SPLAT4(0.0);
    for (int i = 0; i < rows4; i += 4) s0 += TRUCKMPC_LOAD4(c0 + i) * TRUCKMPC_LOAD4(x + i);
    double t0 = sum4(s0);
    for (int i = rows4; i < rows; ++i) t0 += c0[i] * x[i];
    y[j] = t0;
  }
}

namespace {

// out[0..len) = sum_{k in [k0, k1)} coef[k] * base[k * ld + r + (0..len)], for len = 16 or 4 held
// in registers (two independent accumulator chains, even and odd k, hide the latency of the
// multiply-adds) or 1. The core of the Cholesky and inverse kernels; always inlined into them.
template <int kLen>
TRUCKMPC_QP_ALWAYS_INLINE void combineColumns(const double* base, std::ptrdiff_t ld,
                                              const double* coef, int k0, int k1, int r,
                                              double* out) noexcept {
  if constexpr (kLen == 1) {
    double sum = 0.0;
    for (int k = k0; k < k1; ++k) sum += coef[k] * base[k * ld + r];
    out[0] = sum;
  } else {
    constexpr int kVecs = kLen / 4;
    Vec4 even[kVecs], odd[kVecs];
    for (int v = 0; v < kVecs; ++v) even[v] = odd[v] = TRUCKMPC_SPLAT4(0.0);
    int k = k0;
    for (; k + 2 <= k1; k += 2) {
      const double* c0 = base + k * ld + r;
      const double* c1 = c0 + ld;
      const Vec4 a = TRUCKMPC_SPLAT4(coef[k]), b = TRUCKMPC_SPLAT4(coef[k + 1]);
      for (int v = 0; v < kVecs; ++v) {
        even[v] += a * TRUCKMPC_LOAD4(c0 + 4 * v);
        odd[v] += b * TRUCKMPC_LOAD4(c1 + 4 * v);
      }
    }
    if (k < k1) {
      const double* c0 = base + k * ld + r;
      const Vec4 a = TRUCKMPC_SPLAT4(coef[k]);
      for (int v = 0; v < kVecs; ++v) even[v] += a * TRUCKMPC_LOAD4(c0 + 4 * v);
    }
    for (int v = 0; v < kVecs; ++v) TRUCKMPC_STORE4(out + 4 * v, even[v] + odd[v]);
  }
}
}  // namespace

// score[i] = how far v[i] * scale[i] lies outside [lo[i], hi[i]] when it lies beyond the
// tolerance-shifted bounds lo_t[i], hi_t[i] and the constraint is inactive (inactive[i] = 1), else
// 0; returns the largest score. Branch-free selects, so that the loop vectorises.
TRUCKMPC_QP_MULTIVERSION
double violationScores(const double* __restrict v, const double* __restrict scale,
                       const double* __restrict lo, const double* __restrict hi,
                       const double* __restrict lo_t, const double* __restrict hi_t,
                       const double* __restrict inactive, int len,
                       double* __restrict score) noexcept {
  for (int i = 0; i < len; ++i) {
    const double vi = v[i] * scale[i];
    const double dlo = lo[i] - vi, dhi = vi - hi[i];  // computed unconditionally: plain selects
    const double below = vi < lo_t[i] ? dlo : 0.0;
    const double above = vi > hi_t[i] ? dhi : 0.0;
    const double worst = below > above ? below : above;
    score[i] = inactive[i] > 0.0 ? worst : 0.0;
  }
  Vec4 best4 = TRUCKMPC_SPLAT4(0.0);
  int i = 0;
  for (; i + 4 <= len; i += 4) {
    const Vec4 s4 = TRUCKMPC_LOAD4(score + i);
    best4 = TRUCKMPC_MAX4(s4, best4);
  }
  double best = std::max(std::max(best4[0], best4[1]), std::max(best4[2], best4[3]));
  for (; i < len; ++i) best = std::max(best, score[i]);
  return best;
}

// The largest violation of lo[i] <= v[i] * scale[i] <= hi[i], active or not, not divided by the
// bound (0 if none): an upper bound of the relative violation. In explicit vectors, as GCC does
// not vectorise a ?: max reduction without -ffinite-math-only.
TRUCKMPC_QP_MULTIVERSION
double rawViolation(const double* __restrict v, const double* __restrict scale,
                    const double* __restrict lo, const double* __restrict hi, int len) noexcept {
  Vec4 raw4 = TRUCKMPC_SPLAT4(0.0);
  int i = 0;
  for (; i + 4 <= len; i += 4) {
    const Vec4 v4 = TRUCKMPC_LOAD4(v + i) * TRUCKMPC_LOAD4(scale + i);
    const Vec4 dlo = TRUCKMPC_LOAD4(lo + i) - v4, dhi = v4 - TRUCKMPC_LOAD4(hi + i);
    const Vec4 d4 = TRUCKMPC_MAX4(dlo, dhi);
    raw4 = TRUCKMPC_MAX4(d4, raw4);
  }
  double any = std::max(std::max(raw4[0], raw4[1]), std::max(raw4[2], raw4[3]));
  for (; i < len; ++i) {
    const double vi = v[i] * scale[i];
    any = std::max({any, lo[i] - vi, vi - hi[i]});
  }
  return any;
}

// max(0, max_i a[i] b[i]), in explicit vectors (GCC does not vectorise a ?: max reduction
// without -ffinite-math-only).
TRUCKMPC_QP_MULTIVERSION
double maxProduct(const double* __restrict a, const double* __restrict b, int len) noexcept {
  Vec4 best4 = TRUCKMPC_SPLAT4(0.0);
  int i = 0;
  for (; i + 4 <= len; i += 4) {
    const Vec4 p4 = TRUCKMPC_LOAD4(a + i) * TRUCKMPC_LOAD4(b + i);
    best4 = TRUCKMPC_MAX4(p4, best4);
  }
  double best = std::max(std::max(best4[0], best4[1]), std::max(best4[2], best4[3]));
  for (; i < len; ++i) best = std::max(best, a[i] * b[i]);
  return best;
}

// The largest violation of lo[i] <= v[i] * scale[i] <= hi[i], each divided by max(1, |bound|)
// (0 when none is violated; infinite bounds are no constraint). Branch-free, so that it
// vectorises: the quotient is computed unconditionally and selected only for a violation.
TRUCKMPC_QP_MULTIVERSION
double relativeViolation(const double* __restrict v, const double* __restrict scale,
                         const double* __restrict lo, const double* __restrict hi, int len,
                         double* __restrict scratch) noexcept {
  for (int i = 0; i < len; ++i) {
    const double vi = v[i] * scale[i];
    const double below = lo[i] - vi, above = vi - hi[i];
    const bool low_side = below > above;
    const double worst = low_side ? below : above;
    const double bound = std::abs(low_side ? lo[i] : hi[i]);
    const double q = worst / (bound > 1.0 ? bound : 1.0);
    scratch[i] = worst > 0.0 ? q : 0.0;
  }
  Vec4 best4 = TRUCKMPC_SPLAT4(0.0);
  int i = 0;
  for (; i + 4 <= len; i += 4) {
    const Vec4 s4 = TRUCKMPC_LOAD4(scratch + i);
    best4 = TRUCKMPC_MAX4(s4, best4);
  }
  double best = std::max(std::max(best4[0], best4[1]), std::max(best4[2], best4[3]));
  for (; i < len; ++i) best = std::max(best, scratch[i]);
  return best;
}

// lo, hi = l * scale, u * scale (+-inf where |bound| >= big or the row is zero), and the same
// widened by tol * max(1, |bound|) (the violation thresholds). Returns true when some l > u, l =
// +inf, u = -inf, or a zero row's bounds exclude 0 (infeasible). Branch-free, so that it
// vectorises.
TRUCKMPC_QP_MULTIVERSION
bool scaledBounds(const double* __restrict l, const double* __restrict u,
                  const double* __restrict scale, int len, double big, double tol,
                  double* __restrict lo, double* __restrict hi, double* __restrict lo_t,
                  double* __restrict hi_t) noexcept {
  int bad = 0;
  for (int i = 0; i < len; ++i) {
    const double li = l[i], ui = u[i], s = scale[i];
    const bool zero_row = s == 0.0;
    const bool has_lo = li > -big, has_hi = ui < big;
    bad |= static_cast<int>(li > ui);
    bad |= static_cast<int>(li == kInf) | static_cast<int>(ui == -kInf);  // x >= +inf, x <= -inf
    bad |= static_cast<int>(zero_row & ((has_lo & (li > tol)) | (has_hi & (ui < -tol))));
    const double ls = li * s, us = ui * s;  // computed unconditionally: plain selects
    const double lo_i = (has_lo & !zero_row) ? ls : -kInf;
    const double hi_i = (has_hi & !zero_row) ? us : kInf;
    const double alo = std::abs(lo_i), ahi = std::abs(hi_i);
    lo[i] = lo_i;
    hi[i] = hi_i;
    lo_t[i] = lo_i - tol * (alo > 1.0 ? alo : 1.0);
    hi_t[i] = hi_i + tol * (ahi > 1.0 ? ahi : 1.0);
  }
  return bad != 0;
}

// H + shift I = L L' (left-looking Cholesky, lower triangle of h read); false when a pivot is
// <= pivot_floor. Column j is h(j.., j) minus the combination of the earlier columns of L with
// the coefficients L(j, k) (gathered into coef), 16 rows at a time in registers.
TRUCKMPC_QP_MULTIVERSION
bool choleskyKernel(const double* h, int n, double shift, double pivot_floor,
                    double* __restrict coef, double* l) noexcept {
  const auto ld = static_cast<std::ptrdiff_t>(n);
  double acc[16];
  for (int j = 0; j < n; ++j) {
    double* __restrict lj = l + j * ld;
    const double* hj = h + j * ld;
    for (int k = 0; k < j; ++k) coef[k] = l[k * ld + j];
    int i = j;
    auto subtract = [&](int len) {
      for (int t = 0; t < len; ++t) lj[i + t] = hj[i + t] - acc[t];
      i += len;
    };
    while (i + 16 <= n) {
      combineColumns<16>(l, ld, coef, 0, j, i, acc);
      subtract(16);
    }
    while (i + 4 <= n) {
      combineColumns<4>(l, ld, coef, 0, j, i, acc);
      subtract(4);
    }
    while (i < n) {
      combineColumns<1>(l, ld, coef, 0, j, i, acc);
      subtract(1);
    }
    const double pivot = lj[j] + shift;
    if (!(pivot > pivot_floor)) return false;
    const double root = std::sqrt(pivot);
    lj[j] = root;
    const double inv = 1.0 / root;
    for (int r = j + 1; r < n; ++r) lj[r] *= inv;
  }
  return true;
}

// j0 = L^{-T} (upper triangular; its strictly lower triangle is zero on entry and stays so).
// Column i of j0 is row i of Y = L^{-1}: from L Y = I, y_i = (e_i - sum_{k<i} L(i,k) y_k) / L(i,i),
// a combination of the earlier columns of j0 with the coefficients L(i, k) (column k is zero
// below row k, so rows >= r need only k >= r).
TRUCKMPC_QP_MULTIVERSION
void inverseTransposeKernel(const double* l, int n, double* __restrict coef,
                            double* __restrict j0) noexcept {
  const auto ld = static_cast<std::ptrdiff_t>(n);
  double acc[16];
  for (int i = 0; i < n; ++i) {
    double* __restrict ci = j0 + i * ld;
    for (int k = 0; k < i; ++k) coef[k] = l[k * ld + i];
    const double inv = 1.0 / l[i * ld + i];
    int r = 0;
    auto scale = [&](int len) {
      for (int t = 0; t < len; ++t) ci[r + t] = -inv * acc[t];
      r += len;
    };
    while (r + 16 <= i) {
      combineColumns<16>(j0, ld, coef, r, i, r, acc);
      scale(16);
    }
    while (r + 4 <= i) {
      combineColumns<4>(j0, ld, coef, r, i, r, acc);
      scale(4);
    }
    while (r < i) {
      combineColumns<1>(j0, ld, coef, r, i, r, acc);
      scale(1);
    }
    ci[i] = inv;
    for (int q = i + 1; q < n; ++q) ci[q] = 0.0;
  }
}

// out[i] = sum_j a(i, j)^2 for a column-major rows x cols matrix, four columns per sweep; when
// pattern is not null, pattern[g * blocks + b] = 1 if the block b of the column group g has a
// nonzero entry (or a NaN), else 0.
TRUCKMPC_QP_MULTIVERSION
void sumSquaresOfRows(const double* a, int rows, int cols, double* __restrict out,
                      std::uint8_t* __restrict pattern) noexcept {
  for (int i = 0; i < rows; ++i) out[i] = 0.0;
  const auto ld = static_cast<std::ptrdiff_t>(rows);
  const int blocks = detail::numRowBlocks(rows);
  for (int g = 0; g < detail::numColumnGroups(cols); ++g) {
    const int j = 4 * g, width = std::min(4, cols - j);
    const double* c0 = a + j * ld;
    for (int b = 0; b < blocks; ++b) {
      const int i0 = b * detail::kRowBlock, i1 = std::min(rows, i0 + detail::kRowBlock);
      // Whether the block has a nonzero entry, from the entries themselves: a square can
      // underflow to 0 (|a| < 1.5e-162) although a * x does not.
      bool nonzero = false;
#if TRUCKMPC_QP_KERNEL_VECTOR
      if (width == 4 && i1 - i0 == detail::kRowBlock) {
        using Mask4 = decltype(Vec4{} != Vec4{});
        const Vec4 zero = TRUCKMPC_SPLAT4(0.0);
        Mask4 any = zero != zero;
        for (int i = i0; i < i1; i += 4) {
          const Vec4 a0 = TRUCKMPC_LOAD4(c0 + i), a1 = TRUCKMPC_LOAD4(c0 + ld + i),
                     a2 = TRUCKMPC_LOAD4(c0 + 2 * ld + i), a3 = TRUCKMPC_LOAD4(c0 + 3 * ld + i);
          const Vec4 sq = (a0 * a0 + a1 * a1) + (a2 * a2 + a3 * a3);
          TRUCKMPC_STORE4(out + i, TRUCKMPC_LOAD4(out + i) + sq);
          any |= (a0 != zero) | (a1 != zero) | (a2 != zero) | (a3 != zero);
        }
        nonzero = (any[0] | any[1] | any[2] | any[3]) != 0;
      } else
#endif
      {
        for (int i = i0; i < i1; ++i) {
          double sq = 0.0;
          for (int c = 0; c < width; ++c) {
            const double v = c0[c * ld + i];
            sq += v * v;
            nonzero = nonzero || v != 0.0;
          }
          out[i] += sq;
        }
      }
      if (pattern != nullptr) pattern[g * blocks + b] = nonzero ? 1 : 0;
    }
  }
}

// y = A x for a column-major rows x cols matrix with the block pattern of sumSquaresOfRows: the
// zero blocks are skipped.
TRUCKMPC_QP_MULTIVERSION
void gemvBlockSparse(const double* a, int rows, int cols, const std::uint8_t* __restrict pattern,
                     const double* __restrict x, double* __restrict y) noexcept {
  for (int i = 0; i < rows; ++i) y[i] = 0.0;
  const auto ld = static_cast<std::ptrdiff_t>(rows);
  const int blocks = detail::numRowBlocks(rows);
  for (int g = 0; g < detail::numColumnGroups(cols); ++g) {
    const int j = 4 * g, width = std::min(4, cols - j);
    const double* c0 = a + j * ld;
    const std::uint8_t* flags = pattern + g * blocks;
    if (width == 4) {
      const Vec4 x0 = TRUCKMPC_SPLAT4(x[j]), x1 = TRUCKMPC_SPLAT4(x[j + 1]),
                 x2 = TRUCKMPC_SPLAT4(x[j + 2]), x3 = TRUCKMPC_SPLAT4(x[j + 3]);
      for (int b = 0; b < blocks; ++b) {
        if (flags[b] == 0) continue;
        const int i0 = b * detail::kRowBlock, i1 = std::min(rows, i0 + detail::kRowBlock);
        int i = i0;
        for (; i + 4 <= i1; i += 4) {
          const Vec4 sum =
              (TRUCKMPC_LOAD4(c0 + i) * x0 + TRUCKMPC_LOAD4(c0 + ld + i) * x1) +
              (TRUCKMPC_LOAD4(c0 + 2 * ld + i) * x2 + TRUCKMPC_LOAD4(c0 + 3 * ld + i) * x3);
          TRUCKMPC_STORE4(y + i, TRUCKMPC_LOAD4(y + i) + sum);
        }
        for (; i < i1; ++i) {
          y[i] += (c0[i] * x[j] + c0[ld + i] * x[j + 1]) +
                  (c0[2 * ld + i] * x[j + 2] + c0[3 * ld + i] * x[j + 3]);
        }
      }
    } else {
      for (int b = 0; b < blocks; ++b) {
        if (flags[b] == 0) continue;
        const int i0 = b * detail::kRowBlock, i1 = std::min(rows, i0 + detail::kRowBlock);
        for (int c = 0; c < width; ++c) {
          const double xc = x[j + c];
          const double* col = c0 + c * ld;
          for (int i = i0; i < i1; ++i) y[i] += col[i] * xc;
        }
      }
    }
  }
}

// out[i] = sum_j (A B)(i, j)^2 for a column-major rows x inner matrix A and inner x cols matrix
// B (leading dimensions rows and inner); with `upper`, B is upper triangular and column j of B
// is read in its rows 0..j only (rows j+1..j+3 of a block of four columns must hold zeros). Four
// columns of A B at a time, four rows held in registers: each entry of A is loaded once per
// block of columns. When `pattern` is not null (the block pattern of A from sumSquaresOfRows),
// its zero blocks are skipped; when `need` is not null, only the blocks of four rows (and the
// tail rows) with some need[i] > 0 are computed, the other entries of out are left as they are.
TRUCKMPC_QP_MULTIVERSION
void rowSquaresOfProduct(const double* a, int rows, int inner, const double* b, int cols,
                         bool upper, const std::uint8_t* __restrict pattern,
                         const double* __restrict need, double* __restrict out) noexcept {
  const auto lda = static_cast<std::ptrdiff_t>(rows), ldb = static_cast<std::ptrdiff_t>(inner);
  const int blocks = detail::numRowBlocks(rows);
  const int rows4 = rows & ~3;
  auto wanted = [&](int i0, int i1) {
    if (need == nullptr) return true;
    bool any = false;
    for (int i = i0; i < i1; ++i) any = any || need[i] > 0.0;
    return any;
  };
  // Whether the entries of A in rows of block i / kRowBlock, columns 4g..4g+3, can be nonzero.
  auto live = [&](int g, int i) {
    return pattern == nullptr || pattern[g * blocks + i / detail::kRowBlock] != 0;
  };
  for (int i = 0; i < rows4; i += 4) {
    if (!wanted(i, i + 4)) continue;
    Vec4 sum = TRUCKMPC_SPLAT4(0.0);
    int j = 0;
    for (; j + 4 <= cols; j += 4) {
      const int kend = upper ? std::min(inner, j + 4) : inner;
      const double* b0 = b + j * ldb;
      const double* b1 = b0 + ldb;
      const double* b2 = b1 + ldb;
      const double* b3 = b2 + ldb;
      Vec4 t0 = TRUCKMPC_SPLAT4(0.0), t1 = t0, t2 = t0, t3 = t0;
      for (int k0 = 0; k0 < kend; k0 += 4) {
        if (!live(k0 / 4, i)) continue;
        const int k1 = std::min(kend, k0 + 4);
        for (int k = k0; k < k1; ++k) {
          const Vec4 av = TRUCKMPC_LOAD4(a + k * lda + i);
          t0 += av * TRUCKMPC_SPLAT4(b0[k]);
          t1 += av * TRUCKMPC_SPLAT4(b1[k]);
          t2 += av * TRUCKMPC_SPLAT4(b2[k]);
          t3 += av * TRUCKMPC_SPLAT4(b3[k]);
        }
      }
      sum += (t0 * t0 + t1 * t1) + (t2 * t2 + t3 * t3);
    }
    for (; j < cols; ++j) {
      const int kend = upper ? std::min(inner, j + 1) : inner;
      const double* bj = b + j * ldb;
      Vec4 t = TRUCKMPC_SPLAT4(0.0);
      for (int k = 0; k < kend; ++k) t += TRUCKMPC_LOAD4(a + k * lda + i) * TRUCKMPC_SPLAT4(bj[k]);
      sum += t * t;
    }
    TRUCKMPC_STORE4(out + i, sum);
  }
  for (int i = rows4; i < rows; ++i) {
    if (!wanted(i, i + 1)) continue;
    double sum = 0.0;
    for (int j = 0; j < cols; ++j) {
      const int kend = upper ? std::min(inner, j + 1) : inner;
      const double* bj = b + j * ldb;
      double t = 0.0;
      for (int k = 0; k < kend; ++k) t += a[k * lda + i] * bj[k];
      sum += t * t;
    }
    out[i] = sum;
  }
}

// v[i] <- 1 / sqrt(v[i]) for v[i] > 0, 0 for v[i] == 0 (entries are sums of squares); false when
// an entry is not finite. Two plain loops (a zero gives +inf first), so that both vectorise.
TRUCKMPC_QP_MULTIVERSION
bool inverseRootsOrZero(double* v, int len) noexcept {
  // v * 0 is 0 for a finite entry and NaN for NaN or Inf, so the sum tests every entry without
  // overflowing (a sum of the entries themselves could overflow with each one finite).
  Vec4 partial = TRUCKMPC_SPLAT4(0.0);
  int i = 0;
  for (; i + 4 <= len; i += 4) partial += TRUCKMPC_LOAD4(v + i) * 0.0;
  double total = (partial[0] + partial[1]) + (partial[2] + partial[3]);
  for (; i < len; ++i) total += v[i] * 0.0;
  if (total != 0.0) return false;
  for (i = 0; i < len; ++i) v[i] = 1.0 / std::sqrt(v[i]);
  for (i = 0; i < len; ++i) v[i] = v[i] < kInf ? v[i] : 0.0;
  return true;
}

// b <- R^{-1} b for the leading q x q block of the upper-triangular column-major R (leading
// dimension ld): column-oriented, so that each update is a contiguous AXPY on a column of R.
TRUCKMPC_QP_MULTIVERSION
void upperSolve(const double* r, int ld, int q, double* __restrict b) noexcept {
  for (int i = q - 1; i >= 0; --i) {
    const double* __restrict ri = r + static_cast<std::ptrdiff_t>(i) * ld;
    const double bi = b[i] / ri[i];
    b[i] = bi;
    for (int k = 0; k < i; ++k) b[k] -= bi * ri[k];
  }
}

// The Givens-like transform of Powell (1985) on two columns: (a, b) <- (cc a + ss b,
// xny (a + a_new) - b), with xny = ss / (1 + cc) and cc >= 0.
TRUCKMPC_QP_MULTIVERSION
void rotatePair(double* __restrict a, double* __restrict b, int len, double cc, double ss,
                double xny) noexcept {
  for (int k = 0; k < len; ++k) {
    const double t1 = a[k];
    const double t2 = b[k];
    const double na = t1 * cc + t2 * ss;
    a[k] = na;
    b[k] = xny * (t1 + na) - t2;
  }
}

}  // namespace truckmpc::qp::TRUCKMPC_QP_KERNEL_NAMESPACE

#undef TRUCKMPC_LOAD4
#undef TRUCKMPC_STORE4
#undef TRUCKMPC_SPLAT4
#undef TRUCKMPC_MAX4
