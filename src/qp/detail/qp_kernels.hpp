// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#pragma once
// The dense kernels of the QP solver (products, the Cholesky factorisation and L^{-T}, the
// violation scans, the rotations), on raw column-major arrays. Their definitions are in
// qp_kernels_impl.inc, compiled by qp_kernels.cpp with one of two paths chosen at compile time:
// register-blocked four-lane vectors (GCC/Clang vector extensions) where the compiler has them,
// plain scalar loops elsewhere or with the CMake option TRUCKMPC_QP_SCALAR_KERNELS. Both paths
// compute the same sums in the same order (the scalar one keeps the four lane sums), so they
// agree to rounding (tests/qp/test_qp_kernels.cpp).

#include <cstdint>

namespace truckmpc::qp::detail {

/// Whether this build's kernels use the vector extensions (false: the scalar path).
bool kernelsUseVectorExtensions() noexcept;

// The sparsity pattern of C at the granularity of blocks of kRowBlock rows by groups of four
// columns: the rows of a condensed MPC problem that belong to early time steps do not depend on
// the late inputs, so many blocks are zero and the violation scan C x skips them.
inline constexpr int kRowBlock = 16;
inline int numRowBlocks(int rows) {
  return (rows + kRowBlock - 1) / kRowBlock;
}
inline int numColumnGroups(int cols) {
  return (cols + 3) / 4;
}

/// y = A x for a column-major rows x cols matrix.
void gemvColumnMajor(const double* a, int rows, int cols, const double* x, double* y) noexcept;
/// y = A x, skipping the columns whose x entry is zero.
void gemvSparseX(const double* a, int rows, int cols, const double* x, double* y) noexcept;
/// y = A' x (leading dimension ld) for x nonzero only on the runs [start[r], start[r] + len[r]).
void gemvTransposedRuns(const double* a, int ld, int cols, const double* x, const int* start,
                        const int* len, int runs, double* y) noexcept;
/// A(:, c) -= v[c] w for the columns c with v[c] != 0.
void rankOneUpdate(double* a, int rows, int cols, const double* v, const double* w) noexcept;
/// y = A' x for a column-major rows x cols matrix.
void gemvTransposed(const double* a, int rows, int cols, const double* x, double* y) noexcept;
/// score[i] = violation of lo[i] <= v[i] scale[i] <= hi[i] beyond lo_t, hi_t for an inactive
/// constraint (inactive[i] = 1), else 0; returns the largest score.
double violationScores(const double* v, const double* scale, const double* lo, const double* hi,
                       const double* lo_t, const double* hi_t, const double* inactive, int len,
                       double* score) noexcept;
/// The largest violation of lo[i] <= v[i] scale[i] <= hi[i], not divided by the bound (0 if none).
double rawViolation(const double* v, const double* scale, const double* lo, const double* hi,
                    int len) noexcept;
/// max(0, max_i a[i] b[i]).
double maxProduct(const double* a, const double* b, int len) noexcept;
/// The largest violation of lo[i] <= v[i] scale[i] <= hi[i], each divided by max(1, |bound|).
double relativeViolation(const double* v, const double* scale, const double* lo, const double* hi,
                         int len, double* scratch) noexcept;
/// Scaled bounds lo, hi (+-inf for none) and the same widened by tol max(1, |bound|); true when
/// the bounds are infeasible (l > u, l = +inf, u = -inf, a zero row excluding 0).
bool scaledBounds(const double* l, const double* u, const double* scale, int len, double big,
                  double tol, double* lo, double* hi, double* lo_t, double* hi_t) noexcept;
/// H + shift I = L L' (lower triangle of h read, n x n); false when a pivot is <= pivot_floor.
/// coef: n doubles of scratch.
bool choleskyKernel(const double* h, int n, double shift, double pivot_floor, double* coef,
                    double* l) noexcept;
/// j0 = L^{-T} (upper triangular; its strictly lower triangle must be zero on entry). coef: n
/// doubles of scratch.
void inverseTransposeKernel(const double* l, int n, double* coef, double* j0) noexcept;
/// out[i] = sum_j a(i, j)^2; pattern (if not null) receives the nonzero blocks (see kRowBlock).
void sumSquaresOfRows(const double* a, int rows, int cols, double* out,
                      std::uint8_t* pattern) noexcept;
/// y = A x skipping the zero blocks of `pattern` (from sumSquaresOfRows; also valid for the
/// leading cols columns of the matrix it was computed for).
void gemvBlockSparse(const double* a, int rows, int cols, const std::uint8_t* pattern,
                     const double* x, double* y) noexcept;
/// out[i] = sum_j (A B)(i, j)^2 for A rows x inner, B inner x cols (column-major); with `upper`
/// B is upper triangular (column j read in rows 0..j, zeros below the diagonal). pattern (may be
/// null): the block pattern of A (sumSquaresOfRows), whose zero blocks are skipped; need (may be
/// null): only blocks of four rows (and tail rows) holding a need[i] > 0 are written.
void rowSquaresOfProduct(const double* a, int rows, int inner, const double* b, int cols,
                         bool upper, const std::uint8_t* pattern, const double* need,
                         double* out) noexcept;
/// v[i] <- 1 / sqrt(v[i]) (0 for v[i] == 0); false when an entry is not finite.
bool inverseRootsOrZero(double* v, int len) noexcept;
/// b <- R^{-1} b for the leading q x q block of the upper-triangular R (leading dimension ld).
void upperSolve(const double* r, int ld, int q, double* b) noexcept;
/// (a, b) <- (cc a + ss b, xny (a + a_new) - b) (Powell 1985), len entries.
void rotatePair(double* a, double* b, int len, double cc, double ss, double xny) noexcept;

}  // namespace truckmpc::qp::detail
