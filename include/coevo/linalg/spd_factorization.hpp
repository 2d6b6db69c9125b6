// The seam for symmetric positive definite solves (Schur complements, network systems).
#pragma once
#include <concepts>

#include "coevo/core/types.hpp"

namespace coevo::linalg {

enum class FactorStatus { Ok, NotPositiveDefinite, OutOfMemory };

/// A factorization backend: analyze() once per sparsity pattern, factorize() per matrix,
/// then solve(). factorize() must report loss of definiteness rather than silently
/// computing an indefinite LDL^T.
template <typename F>
concept SpdFactorization = requires(F f, const typename F::Matrix& A, const Vec& b, Vec& x) {
  typename F::Matrix;
  f.analyze(A);
  { f.factorize(A) } -> std::same_as<FactorStatus>;
  f.solve(b, x);
};

/// Y = A^{-1} B for a block of right-hand sides with the last successful factorize(), column by
/// column through F::solve. A backend with a blocked solve overloads it (DenseCholesky).
template <SpdFactorization F>
void solve_block(const F& f, const Mat& B, Mat& Y) {
  Y.resize(B.rows(), B.cols());
  Vec y;
  for (Index j = 0; j < B.cols(); ++j) {
    const Vec b = B.col(j);
    f.solve(b, y);
    Y.col(j) = y;
  }
}

/// Factorizes A and solves A Y = B; false (Y untouched) when A is not positive definite (or the
/// backend ran out of memory).
template <SpdFactorization F>
[[nodiscard]] bool factorize_and_solve(F& f, const typename F::Matrix& A, const Mat& B, Mat& Y) {
  if (f.factorize(A) != FactorStatus::Ok) return false;
  solve_block(f, B, Y);
  return true;
}

}  // namespace coevo::linalg
