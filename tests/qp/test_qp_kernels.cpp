// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// The two paths of the QP solver's kernels (src/qp/detail/qp_kernels_impl.inc): the four-lane
// GCC/Clang vector extensions and the portable scalar loops, compiled here side by side under
// two namespaces, and the path the library was built with (truckmpc::qp::detail), agree on
// seeded random data to 1e-12 relative to the size of each result. Both paths add in the same
// order, so the differences are a few roundings (the block sums of squares of sumSquaresOfRows
// are associated differently); sizes cover the 16-, 4- and 1-wide tails of every loop.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <vector>

#define TRUCKMPC_QP_KERNEL_NAMESPACE kernels_scalar
#define TRUCKMPC_QP_KERNEL_VECTOR 0
#include "qp/detail/qp_kernels_impl.inc"
#undef TRUCKMPC_QP_KERNEL_NAMESPACE
#undef TRUCKMPC_QP_KERNEL_VECTOR
#if defined(__GNUC__)
#define TRUCKMPC_QP_HAVE_VECTOR_KERNELS 1
#define TRUCKMPC_QP_KERNEL_NAMESPACE kernels_vector
#define TRUCKMPC_QP_KERNEL_VECTOR 1
#include "qp/detail/qp_kernels_impl.inc"
#undef TRUCKMPC_QP_KERNEL_NAMESPACE
#undef TRUCKMPC_QP_KERNEL_VECTOR
#else
#define TRUCKMPC_QP_HAVE_VECTOR_KERNELS 0
#endif

namespace truckmpc::qp {
namespace {

using Vec = std::vector<double>;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kRelTol = 1e-12;

// One implementation of every kernel, by address.
struct Kernels {
  decltype(&detail::gemvColumnMajor) gemvColumnMajor;
  decltype(&detail::gemvSparseX) gemvSparseX;
  decltype(&detail::gemvTransposedRuns) gemvTransposedRuns;
  decltype(&detail::rankOneUpdate) rankOneUpdate;
  decltype(&detail::gemvTransposed) gemvTransposed;
  decltype(&detail::violationScores) violationScores;
  decltype(&detail::rawViolation) rawViolation;
  decltype(&detail::maxProduct) maxProduct;
  decltype(&detail::relativeViolation) relativeViolation;
  decltype(&detail::scaledBounds) scaledBounds;
  decltype(&detail::choleskyKernel) choleskyKernel;
  decltype(&detail::inverseTransposeKernel) inverseTransposeKernel;
  decltype(&detail::sumSquaresOfRows) sumSquaresOfRows;
  decltype(&detail::gemvBlockSparse) gemvBlockSparse;
  decltype(&detail::inverseRootsOrZero) inverseRootsOrZero;
  decltype(&detail::rowSquaresOfProduct) rowSquaresOfProduct;
  decltype(&detail::upperSolve) upperSolve;
  decltype(&detail::rotatePair) rotatePair;
};

#define TRUCKMPC_KERNELS_OF(ns)                                                             \
  Kernels {                                                                                 \
    &ns::gemvColumnMajor, &ns::gemvSparseX, &ns::gemvTransposedRuns, &ns::rankOneUpdate,    \
        &ns::gemvTransposed, &ns::violationScores, &ns::rawViolation, &ns::maxProduct,      \
        &ns::relativeViolation, &ns::scaledBounds, &ns::choleskyKernel,                     \
        &ns::inverseTransposeKernel, &ns::sumSquaresOfRows, &ns::gemvBlockSparse,           \
        &ns::inverseRootsOrZero, &ns::rowSquaresOfProduct, &ns::upperSolve, &ns::rotatePair \
  }

struct Variant {
  std::string name;
  Kernels k;
};

// The reference (the scalar path) and the variants compared with it.
const Kernels kScalar = TRUCKMPC_KERNELS_OF(kernels_scalar);
std::vector<Variant> variants() {
  std::vector<Variant> out;
#if TRUCKMPC_QP_HAVE_VECTOR_KERNELS
  out.push_back({"vector", TRUCKMPC_KERNELS_OF(kernels_vector)});
#endif
  out.push_back({detail::kernelsUseVectorExtensions() ? "library (vector)" : "library (scalar)",
                 TRUCKMPC_KERNELS_OF(detail)});
  return out;
}

const int kSizes[] = {1, 3, 4, 5, 16, 17, 21, 42, 45};

Vec randomVec(std::mt19937& rng, int len, double zero_share = 0.0) {
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Vec v(static_cast<std::size_t>(std::max(len, 1)));
  for (auto& x : v) x = unit(rng) < zero_share ? 0.0 : normal(rng);
  return v;
}

// Entrywise |a - b| <= kRelTol max(1e-300, ||a||_inf) (also equal infinities and NaN patterns).
void expectClose(const Vec& a, const Vec& b, int len, const std::string& what) {
  double scale = 1e-300;
  for (int i = 0; i < len; ++i)
    if (std::isfinite(a[i])) scale = std::max(scale, std::abs(a[i]));
  for (int i = 0; i < len; ++i) {
    if (!std::isfinite(a[i]) || !std::isfinite(b[i])) {
      EXPECT_TRUE(a[i] == b[i] || (std::isnan(a[i]) && std::isnan(b[i])))
          << what << " [" << i << "]: " << a[i] << " vs " << b[i];
      continue;
    }
    EXPECT_LE(std::abs(a[i] - b[i]), kRelTol * scale)
        << what << " [" << i << "]: " << a[i] << " vs " << b[i];
  }
}

void expectCloseScalar(double a, double b, const std::string& what) {
  expectClose(Vec{a}, Vec{b}, 1, what);
}

// A random symmetric positive definite n x n matrix (column-major), M M' + n I.
Vec spd(std::mt19937& rng, int n) {
  const Vec m = randomVec(rng, n * n);
  Vec h(static_cast<std::size_t>(n * n), 0.0);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      double s = i == j ? n : 0.0;
      for (int k = 0; k < n; ++k) s += m[i + k * n] * m[j + k * n];
      h[i + j * n] = s;
    }
  return h;
}

TEST(QpKernels, ProductsAgree) {
  std::mt19937 rng(11);
  for (const Variant& var : variants()) {
    const Kernels& k = var.k;
    for (int rows : kSizes) {
      for (int cols : kSizes) {
        const std::string at = var.name + " " + std::to_string(rows) + "x" + std::to_string(cols);
        const Vec a = randomVec(rng, rows * cols);
        const Vec x = randomVec(rng, std::max(rows, cols), 0.3);
        Vec y0(rows + cols), y1(rows + cols);
        kScalar.gemvColumnMajor(a.data(), rows, cols, x.data(), y0.data());
        k.gemvColumnMajor(a.data(), rows, cols, x.data(), y1.data());
        expectClose(y0, y1, rows, "gemvColumnMajor " + at);
        kScalar.gemvSparseX(a.data(), rows, cols, x.data(), y0.data());
        k.gemvSparseX(a.data(), rows, cols, x.data(), y1.data());
        expectClose(y0, y1, rows, "gemvSparseX " + at);
        kScalar.gemvTransposed(a.data(), rows, cols, x.data(), y0.data());
        k.gemvTransposed(a.data(), rows, cols, x.data(), y1.data());
        expectClose(y0, y1, cols, "gemvTransposed " + at);
        const int start[2] = {0, rows / 2}, len[2] = {std::min(2, rows), rows - rows / 2};
        kScalar.gemvTransposedRuns(a.data(), rows, cols, x.data(), start, len, 2, y0.data());
        k.gemvTransposedRuns(a.data(), rows, cols, x.data(), start, len, 2, y1.data());
        expectClose(y0, y1, cols, "gemvTransposedRuns " + at);
        Vec a0 = a, a1 = a;
        const Vec w = randomVec(rng, rows);
        kScalar.rankOneUpdate(a0.data(), rows, cols, x.data(), w.data());
        k.rankOneUpdate(a1.data(), rows, cols, x.data(), w.data());
        expectClose(a0, a1, rows * cols, "rankOneUpdate " + at);
        // Block-sparse C: some zero blocks of 16 rows x 4 columns.
        Vec c = a;
        for (int j = 0; j < cols; ++j)
          for (int i = 0; i < rows; ++i)
            if ((i / detail::kRowBlock + j / 4) % 3 == 1) c[i + j * rows] = 0.0;
        const std::size_t npat =
            static_cast<std::size_t>(detail::numColumnGroups(cols)) * detail::numRowBlocks(rows);
        std::vector<std::uint8_t> p0(npat), p1(npat);
        kScalar.sumSquaresOfRows(c.data(), rows, cols, y0.data(), p0.data());
        k.sumSquaresOfRows(c.data(), rows, cols, y1.data(), p1.data());
        expectClose(y0, y1, rows, "sumSquaresOfRows " + at);
        EXPECT_EQ(p0, p1) << "sumSquaresOfRows pattern " << at;
        Vec r0 = y0, r1 = y0;
        EXPECT_EQ(kScalar.inverseRootsOrZero(r0.data(), rows),
                  k.inverseRootsOrZero(r1.data(), rows));
        expectClose(r0, r1, rows, "inverseRootsOrZero " + at);
        kScalar.gemvBlockSparse(c.data(), rows, cols, p0.data(), x.data(), y0.data());
        k.gemvBlockSparse(c.data(), rows, cols, p0.data(), x.data(), y1.data());
        expectClose(y0, y1, rows, "gemvBlockSparse " + at);
      }
    }
  }
}

TEST(QpKernels, ViolationScansAgree) {
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (const Variant& var : variants()) {
    const Kernels& k = var.k;
    for (int len : kSizes) {
      const std::string at = var.name + " len " + std::to_string(len);
      const Vec v = randomVec(rng, len), scale = randomVec(rng, len, 0.1);
      Vec l = randomVec(rng, len), u(len), inactive(len);
      for (int i = 0; i < len; ++i) {
        u[i] = l[i] + 0.5 * unit(rng);
        if (unit(rng) < 0.2) l[i] = -kInf;
        if (unit(rng) < 0.2) u[i] = kInf;
        inactive[i] = unit(rng) < 0.3 ? 0.0 : 1.0;
      }
      Vec lo0(len), hi0(len), lt0(len), ht0(len), lo1(len), hi1(len), lt1(len), ht1(len);
      const bool bad0 = kScalar.scaledBounds(l.data(), u.data(), scale.data(), len, 1e20, 1e-9,
                                             lo0.data(), hi0.data(), lt0.data(), ht0.data());
      const bool bad1 = k.scaledBounds(l.data(), u.data(), scale.data(), len, 1e20, 1e-9,
                                       lo1.data(), hi1.data(), lt1.data(), ht1.data());
      EXPECT_EQ(bad0, bad1) << at;
      expectClose(lo0, lo1, len, "scaledBounds lo " + at);
      expectClose(hi0, hi1, len, "scaledBounds hi " + at);
      expectClose(lt0, lt1, len, "scaledBounds lo_t " + at);
      expectClose(ht0, ht1, len, "scaledBounds hi_t " + at);
      Vec s0(len), s1(len);
      expectCloseScalar(
          kScalar.violationScores(v.data(), scale.data(), lo0.data(), hi0.data(), lt0.data(),
                                  ht0.data(), inactive.data(), len, s0.data()),
          k.violationScores(v.data(), scale.data(), lo0.data(), hi0.data(), lt0.data(), ht0.data(),
                            inactive.data(), len, s1.data()),
          "violationScores " + at);
      expectClose(s0, s1, len, "violationScores scores " + at);
      expectCloseScalar(kScalar.rawViolation(v.data(), scale.data(), lo0.data(), hi0.data(), len),
                        k.rawViolation(v.data(), scale.data(), lo0.data(), hi0.data(), len),
                        "rawViolation " + at);
      expectCloseScalar(kScalar.maxProduct(v.data(), scale.data(), len),
                        k.maxProduct(v.data(), scale.data(), len), "maxProduct " + at);
      double plain = 0.0;
      for (int i = 0; i < len; ++i) plain = std::max(plain, v[i] * scale[i]);
      EXPECT_EQ(kScalar.maxProduct(v.data(), scale.data(), len), plain) << at;
      expectCloseScalar(
          kScalar.relativeViolation(v.data(), scale.data(), lo0.data(), hi0.data(), len, s0.data()),
          k.relativeViolation(v.data(), scale.data(), lo0.data(), hi0.data(), len, s1.data()),
          "relativeViolation " + at);
    }
  }
}

TEST(QpKernels, FactorisationsAndRotationsAgree) {
  std::mt19937 rng(13);
  for (const Variant& var : variants()) {
    const Kernels& k = var.k;
    for (int n : kSizes) {
      const std::string at = var.name + " n " + std::to_string(n);
      const Vec h = spd(rng, n);
      Vec coef(n), l0(n * n, 0.0), l1(n * n, 0.0);
      ASSERT_TRUE(kScalar.choleskyKernel(h.data(), n, 1e-3, 1e-12, coef.data(), l0.data()));
      ASSERT_TRUE(k.choleskyKernel(h.data(), n, 1e-3, 1e-12, coef.data(), l1.data()));
      // Only the lower triangle is written.
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < j; ++i) l0[i + j * n] = l1[i + j * n] = 0.0;
      expectClose(l0, l1, n * n, "choleskyKernel " + at);
      Vec j0(n * n, 0.0), j1(n * n, 0.0);
      kScalar.inverseTransposeKernel(l0.data(), n, coef.data(), j0.data());
      k.inverseTransposeKernel(l0.data(), n, coef.data(), j1.data());
      expectClose(j0, j1, n * n, "inverseTransposeKernel " + at);
      // Row sums of squares of C L^{-T} (triangular) and of C times a full matrix, with C's zero
      // blocks skipped and only the rows with need > 0 (by blocks of four) written; against the
      // plain triple loop too.
      for (int rows : kSizes) {
        Vec c = randomVec(rng, rows * n, 0.3);
        for (int j = 0; j < n; ++j)
          for (int i = 0; i < rows; ++i)
            if ((i / detail::kRowBlock + j / 4) % 3 == 1) c[i + j * rows] = 0.0;
        std::vector<std::uint8_t> pattern(static_cast<std::size_t>(detail::numColumnGroups(n)) *
                                          detail::numRowBlocks(rows));
        Vec sq(rows);
        kScalar.sumSquaresOfRows(c.data(), rows, n, sq.data(), pattern.data());
        const Vec full = randomVec(rng, n * n), need = randomVec(rng, rows, 0.5);
        for (const bool upper : {true, false}) {
          const double* b = upper ? j0.data() : full.data();
          Vec ref(rows, 0.0);
          for (int i = 0; i < rows; ++i)
            for (int j = 0; j < n; ++j) {
              double t = 0.0;
              for (int q = 0; q < n; ++q) t += c[i + q * rows] * b[q + j * n];
              ref[i] += t * t;
            }
          for (const bool masked : {false, true}) {
            Vec o0(rows, -1.0), o1(rows, -1.0);
            const double* nd = masked ? need.data() : nullptr;
            kScalar.rowSquaresOfProduct(c.data(), rows, n, b, n, upper, pattern.data(), nd,
                                        o0.data());
            k.rowSquaresOfProduct(c.data(), rows, n, b, n, upper, pattern.data(), nd, o1.data());
            const std::string what = "rowSquaresOfProduct " + at + " rows " + std::to_string(rows) +
                                     (masked ? " masked" : "");
            expectClose(o0, o1, rows, what);
            for (int i = 0; i < rows; ++i) {
              const int b4 = i < (rows & ~3) ? i & ~3 : i, e4 = i < (rows & ~3) ? b4 + 4 : i + 1;
              bool wanted = !masked;
              for (int t = b4; t < e4; ++t) wanted = wanted || need[t] > 0.0;
              if (wanted)
                EXPECT_NEAR(o0[i], ref[i], 1e-12 * std::max(1.0, ref[i]))
                    << what << " [" << i << "]";
              else
                EXPECT_EQ(o0[i], -1.0) << what << " [" << i << "] written";
            }
          }
        }
      }
      Vec b0 = randomVec(rng, n), b1 = b0;
      kScalar.upperSolve(j0.data(), n, n, b0.data());
      k.upperSolve(j0.data(), n, n, b1.data());
      expectClose(b0, b1, n, "upperSolve " + at);
      Vec a0 = randomVec(rng, n), c0 = randomVec(rng, n), a1 = a0, c1 = c0;
      kScalar.rotatePair(a0.data(), c0.data(), n, 0.6, 0.8, 0.5);
      k.rotatePair(a1.data(), c1.data(), n, 0.6, 0.8, 0.5);
      expectClose(a0, a1, n, "rotatePair a " + at);
      expectClose(c0, c1, n, "rotatePair b " + at);
    }
  }
}

// An indefinite matrix fails in both paths at the same pivot.
TEST(QpKernels, CholeskyRejectsTheSameMatrices) {
  const int n = 21;
  std::mt19937 rng(14);
  Vec h = spd(rng, n);
  h[7 + 7 * n] = -1.0;
  Vec coef(n), l(n * n);
  for (const Variant& var : variants()) {
    EXPECT_FALSE(kScalar.choleskyKernel(h.data(), n, 0.0, 1e-12, coef.data(), l.data()));
    EXPECT_FALSE(var.k.choleskyKernel(h.data(), n, 0.0, 1e-12, coef.data(), l.data())) << var.name;
  }
}

}  // namespace
}  // namespace truckmpc::qp
