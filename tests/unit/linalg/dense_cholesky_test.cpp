#include "coevo/linalg/dense_cholesky.hpp"

#include <gtest/gtest.h>

TEST(DenseCholesky, SolvesAndDetectsIndefinite) {
  coevo::Mat A(3, 3);
  A << 4, 1, 0, 1, 3, 1, 0, 1, 2;
  coevo::linalg::DenseCholesky chol;
  ASSERT_EQ(chol.factorize(A), coevo::linalg::FactorStatus::Ok);
  coevo::Vec x;
  const coevo::Vec b = coevo::Vec::Ones(3);
  chol.solve(b, x);
  EXPECT_LE((A * x - b).norm(), 1e-14);
  A(2, 2) = -1;
  EXPECT_EQ(chol.factorize(A), coevo::linalg::FactorStatus::NotPositiveDefinite);
}

// factorize_and_solve: the blocked overload of DenseCholesky and the generic column-by-column
// solve_block (what CholmodLLT uses) against the residual, and the indefinite case.
namespace {
struct ColumnwiseDense {  // DenseCholesky without its blocked overload: the generic path
  using Matrix = coevo::Mat;
  coevo::linalg::DenseCholesky f;
  void analyze(const Matrix& A) { f.analyze(A); }
  coevo::linalg::FactorStatus factorize(const Matrix& A) { return f.factorize(A); }
  void solve(const coevo::Vec& b, coevo::Vec& x) const { f.solve(b, x); }
};
}  // namespace

TEST(DenseCholesky, FactorizeAndSolveForABlock) {
  coevo::Mat A(3, 3), B(3, 2);
  A << 4, 1, 0, 1, 3, 1, 0, 1, 2;
  B << 1, 0, 2, -1, 0, 3;
  coevo::linalg::DenseCholesky chol;
  ColumnwiseDense cols;
  coevo::Mat Y, Yc;
  ASSERT_TRUE(coevo::linalg::factorize_and_solve(chol, A, B, Y));
  ASSERT_TRUE(coevo::linalg::factorize_and_solve(cols, A, B, Yc));
  EXPECT_LE((A * Y - B).norm(), 1e-14 * B.norm());
  EXPECT_LE((A * Yc - B).norm(), 1e-14 * B.norm());
  A(2, 2) = -1;
  coevo::Mat Z(1, 1);
  Z << 7;
  EXPECT_FALSE(coevo::linalg::factorize_and_solve(chol, A, B, Z));
  EXPECT_EQ(Z(0, 0), 7.0);  // untouched
}
