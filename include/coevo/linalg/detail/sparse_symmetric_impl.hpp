// Definitions for linalg/sparse_symmetric.hpp (included at its bottom).
#pragma once
#include <algorithm>
#include <cmath>
#include <vector>

namespace coevo::linalg {

// A == A^T exactly (pattern and values), proven in one pass over the entries: for a compressed
// CSC matrix with sorted row indices, the partners (j, i) of the entries (i, j) of the columns
// j = 0, 1, ... are met in column i in increasing row order, so one cursor per column finds each
// in O(1). Every entry is matched with a distinct partner of equal value (the cursors only move
// forward), so the entries of A and of A^T are the same multiset. False means "not proven"
// (unsorted or uncompressed storage, an explicit zero on one side only, or not exactly
// symmetric): the caller then falls back to a tolerance check.
inline bool exactly_symmetric(const SpMat& A) {
  if (!A.isCompressed() || A.rows() != A.cols()) return false;
  const Index n = A.cols();
  const int* outer = A.outerIndexPtr();
  const int* inner = A.innerIndexPtr();
  const double* val = A.valuePtr();
  std::vector<int> cursor(outer, outer + n);
  for (Index j = 0; j < n; ++j)
    for (int p = outer[j]; p < outer[j + 1]; ++p) {
      const int i = inner[p];
      const int q = cursor[static_cast<std::size_t>(i)];
      if (q >= outer[i + 1] || inner[q] != j || !(val[q] == val[p])) return false;
      cursor[static_cast<std::size_t>(i)] = q + 1;
    }
  return true;
}

inline ShiftedSymmetric::ShiftedSymmetric(const SpMat& A, double shift, double sign)
    : m_A(&A), m_shift(shift), m_sign(sign), m_diag(Vec::Constant(A.rows(), shift)) {
  const Index n = A.rows();
  const int* outer = A.outerIndexPtr();
  const int* inner = A.innerIndexPtr();
  const double* val = A.valuePtr();
  for (Index i = 0; i < n; ++i) {
    int terms = 1;
    for (int p = outer[i]; p < outer[i + 1]; ++p) {
      if (inner[p] == i) m_diag(i) = shift + sign * val[p];
      else ++terms;
    }
    m_max_terms = std::max(m_max_terms, terms);
  }
}

inline void ShiftedSymmetric::apply(const Block& X, Block& Y, Vec* pdot) const {
  Y.resize(rows(), X.cols());
  if (pdot != nullptr) pdot->setZero(X.cols());
  apply_raw(X.data(), Y.data(), X.cols(), pdot != nullptr ? pdot->data() : nullptr);
}

namespace detail {
// Y = P X on row-major n x m storage, the width M fixed at compile time (0: runtime m) so that the
// inner loops over the m right-hand sides are unrolled and vectorized.
template <int M>
void shifted_apply(const SpMat& A, const Vec& diag, double sign, const double* x, double* y, Index m_rt,
                   double* pdot, Index i0, Index i1) {
  const Index m = M > 0 ? M : m_rt;
  const int* outer = A.outerIndexPtr();
  const int* inner = A.innerIndexPtr();
  const double* val = A.valuePtr();
  double acc[M > 0 ? M : 1];
  std::vector<double> acc_rt(M > 0 ? 0 : static_cast<std::size_t>(m));
  double* a = M > 0 ? acc : acc_rt.data();
  // The rows x_k are gathered at random (a random graph has no locality): the product is bound by
  // memory latency, so the row needed kPrefetch entries ahead is prefetched (both cache lines of
  // a row of m doubles; 2x faster at n = 1e6, m = 9; no change to the arithmetic). Not for
  // m = 1 (the vector stays in cache; no gain measured).
  constexpr int kPrefetch = 16;
  const int p_end = (M != 1 && i1 > i0) ? outer[i1] : 0;
  for (Index i = i0; i < i1; ++i) {
    const double* xi = x + i * m;
    const double d = diag(i);
    for (Index j = 0; j < m; ++j) a[j] = d * xi[j];
    const int pe = outer[i + 1];
    for (int p = outer[i]; p < pe; ++p) {
      if (p + kPrefetch < p_end) {
        const double* xf = x + static_cast<Index>(inner[p + kPrefetch]) * m;
        __builtin_prefetch(xf);
        __builtin_prefetch(xf + (m - 1));
      }
      const Index k = inner[p];
      const double v = k == i ? 0.0 : sign * val[p];
      const double* xk = x + k * m;
      for (Index j = 0; j < m; ++j) a[j] += v * xk[j];
    }
    double* yi = y + i * m;
    for (Index j = 0; j < m; ++j) yi[j] = a[j];
    if (pdot != nullptr)
      for (Index j = 0; j < m; ++j) pdot[j] += xi[j] * a[j];
  }
}

}  // namespace detail

inline void ShiftedSymmetric::apply_raw(const double* x, double* y, Index m, double* pdot) const {
  apply_rows(x, y, m, pdot, 0, rows());
}

inline void ShiftedSymmetric::apply_rows(const double* x, double* y, Index m, double* pdot, Index i0, Index i1) const {
  switch (m) {
    case 1: detail::shifted_apply<1>(*m_A, m_diag, m_sign, x, y, m, pdot, i0, i1); break;
    case 2: detail::shifted_apply<2>(*m_A, m_diag, m_sign, x, y, m, pdot, i0, i1); break;
    case 4: detail::shifted_apply<4>(*m_A, m_diag, m_sign, x, y, m, pdot, i0, i1); break;
    case 5: detail::shifted_apply<5>(*m_A, m_diag, m_sign, x, y, m, pdot, i0, i1); break;
    case 8: detail::shifted_apply<8>(*m_A, m_diag, m_sign, x, y, m, pdot, i0, i1); break;
    case 9: detail::shifted_apply<9>(*m_A, m_diag, m_sign, x, y, m, pdot, i0, i1); break;
    case 10: detail::shifted_apply<10>(*m_A, m_diag, m_sign, x, y, m, pdot, i0, i1); break;
    case 16: detail::shifted_apply<16>(*m_A, m_diag, m_sign, x, y, m, pdot, i0, i1); break;
    default: detail::shifted_apply<0>(*m_A, m_diag, m_sign, x, y, m, pdot, i0, i1); break;
  }
}

inline double ShiftedSymmetric::residual(const Block& B, const Block& Y, Block& R) const {
  const Index n = rows(), m = Y.cols();
  R.resize(n, m);
  const int* outer = m_A->outerIndexPtr();
  const int* inner = m_A->innerIndexPtr();
  const double* val = m_A->valuePtr();
  const double* yv = Y.data();
  std::vector<double> acc(static_cast<std::size_t>(m)), ab(static_cast<std::size_t>(m));
  double abs2 = 0.0;
  for (Index i = 0; i < n; ++i) {
    const double d = m_diag(i);
    const double* yi = yv + i * m;
    for (Index j = 0; j < m; ++j) {
      acc[static_cast<std::size_t>(j)] = d * yi[j];
      ab[static_cast<std::size_t>(j)] = std::abs(d * yi[j]);
    }
    for (int p = outer[i]; p < outer[i + 1]; ++p) {
      const Index k = inner[p];
      if (k == i) continue;
      const double v = m_sign * val[p];
      const double* yk = yv + k * m;
      for (Index j = 0; j < m; ++j) {
        acc[static_cast<std::size_t>(j)] += v * yk[j];
        ab[static_cast<std::size_t>(j)] += std::abs(v * yk[j]);
      }
    }
    for (Index j = 0; j < m; ++j) {
      const double b = B(i, j);
      R(i, j) = b - acc[static_cast<std::size_t>(j)];
      const double t = std::abs(b) + ab[static_cast<std::size_t>(j)];
      abs2 += t * t;
    }
  }
  return std::sqrt(abs2);
}

inline bool ShiftedSymmetric::m_matrix_test(const Vec& x, double g) const {
  const Index n = rows();
  const int* outer = m_A->outerIndexPtr();
  const int* inner = m_A->innerIndexPtr();
  const double* val = m_A->valuePtr();
  for (Index i = 0; i < n; ++i) {
    if (!(x(i) > 0.0)) return false;
    double y = m_diag(i) * x(i), e = std::abs(m_diag(i) * x(i));
    for (int p = outer[i]; p < outer[i + 1]; ++p) {
      const Index k = inner[p];
      if (k == i) continue;
      const double v = m_sign * val[p];
      if (v > 0.0) return false;  // not a Z-matrix
      y += v * x(k);
      e += std::abs(v * x(k));
    }
    if (!(y - g * e > 0.0)) return false;
  }
  return true;
}

}  // namespace coevo::linalg
