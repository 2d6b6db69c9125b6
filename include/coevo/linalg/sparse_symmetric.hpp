// Sparse symmetric matrices for the Krylov kernels: the exact symmetry proof, row-major blocks of
// right-hand sides, and P = shift I + sign A applied row by row without forming P.
// Header-only; definitions in detail/sparse_symmetric_impl.hpp.
#pragma once
#include <Eigen/Core>

#include "coevo/core/types.hpp"

namespace coevo::linalg {

/// A == A^T exactly (pattern and values), proven in one pass over the entries with one cursor
/// per column (O(nnz), no transpose formed). Needs compressed storage with sorted row indices
/// (Eigen's usual state); false means "not proven": not exactly symmetric, or an explicit zero on
/// one side only, or unsorted storage (callers then use a tolerance check).
[[nodiscard]] inline bool exactly_symmetric(const SpMat& A);

/// An n x m block stored row by row (the m right-hand sides of one node are contiguous): the
/// block CG and Lanczos kernels read a row of A once and update all m columns with it.
using Block = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// P = shift I + sign A for a sparse symmetric A (both triangles stored, compressed), applied
/// without forming P: row i of A is read from column i of the CSC storage (symmetry), the
/// diagonal is p_ii = fl(shift + sign a_ii) (shift alone where A has no diagonal entry).
/// Keeps a pointer to A: A must outlive the object.
class ShiftedSymmetric {
 public:
  inline ShiftedSymmetric(const SpMat& A, double shift, double sign);
  [[nodiscard]] Index rows() const { return m_diag.size(); }
  [[nodiscard]] double shift() const { return m_shift; }
  [[nodiscard]] double sign() const { return m_sign; }
  [[nodiscard]] const Vec& diagonal() const { return m_diag; }
  /// Largest number of stored entries in a row of P (diagonal included): the length k of the
  /// dot products in the rounding allowance gamma_{k+2} of residual().
  [[nodiscard]] int max_row_terms() const { return m_max_terms; }
  /// Y = P X; with pdot, also pdot(j) = sum_i X(i, j) Y(i, j).
  inline void apply(const Block& X, Block& Y, Vec* pdot = nullptr) const;
  /// The same on raw row-major storage (n x m; pdot of length m, zeroed by the caller, or null).
  inline void apply_raw(const double* x, double* y, Index m, double* pdot) const;
  /// Rows [i0, i1) of the same (y and x are the whole n x m blocks; pdot sums over those rows).
  inline void apply_rows(const double* x, double* y, Index m, double* pdot, Index i0, Index i1) const;
  /// R = B - P Y; returns || |B| + |P| |Y| ||_F (computed in the same pass), so that
  /// ||fl(R) - (B - P Y)||_F <= gamma_{k+2} times it, k = max_row_terms().
  inline double residual(const Block& B, const Block& Y, Block& R) const;
  /// The M-matrix test for a Z-matrix P (off-diagonal <= 0): x > 0 and
  /// P x - g |P| |x| > 0 componentwise (g = the rounding allowance) prove that P is a
  /// nonsingular M-matrix, i.e. (P symmetric) positive definite.
  [[nodiscard]] inline bool m_matrix_test(const Vec& x, double g) const;

 private:
  const SpMat* m_A;
  double m_shift, m_sign;
  Vec m_diag;
  int m_max_terms = 1;
};

}  // namespace coevo::linalg

#include "coevo/linalg/detail/sparse_symmetric_impl.hpp"
