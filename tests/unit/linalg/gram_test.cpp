// linalg::column_gram against the sparse product B^T B (bit for bit) and the dense product.
#include "coevo/linalg/gram.hpp"

#include <gtest/gtest.h>

#include <random>
#include <vector>

namespace {

using coevo::Index;
using coevo::Mat;
using coevo::SpMat;

SpMat random_tall(Index n, Index m, double density, unsigned seed) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> val(-1.0, 1.0), u(0.0, 1.0);
  std::vector<coevo::Triplet> t;
  for (Index i = 0; i < n; ++i)
    for (Index j = 0; j < m; ++j)
      if (u(gen) < density) t.emplace_back(static_cast<int>(i), static_cast<int>(j), val(gen));
  SpMat B(n, m);
  B.setFromTriplets(t.begin(), t.end());
  return B;
}

TEST(ColumnGram, EqualsTheSparseProductBitForBitAndTheDenseOne) {
  const SpMat B = random_tall(5000, 7, 0.3, 11);
  const Mat G = coevo::linalg::column_gram(B);
  const Mat S = Mat(SpMat(B.transpose() * B));
  EXPECT_EQ((G - S).cwiseAbs().maxCoeff(), 0.0);  // the same sums in the same order
  const Mat Bd = Mat(B);
  const Mat D = Bd.transpose() * Bd;  // independent: dense, other summation order
  EXPECT_LE((G - D).cwiseAbs().maxCoeff(), 1e-12 * D.cwiseAbs().maxCoeff());
  EXPECT_EQ((G - G.transpose()).cwiseAbs().maxCoeff(), 0.0);
}

TEST(ColumnGram, NonCompressedStorageAndEmptyColumns) {
  SpMat B(6, 3);
  B.insert(0, 0) = 2.0;
  B.insert(4, 0) = -1.0;
  B.insert(4, 2) = 3.0;  // column 1 stays empty; B is not compressed
  ASSERT_FALSE(B.isCompressed());
  const Mat G = coevo::linalg::column_gram(B);
  Mat expected = Mat::Zero(3, 3);
  expected(0, 0) = 5.0;
  expected(0, 2) = expected(2, 0) = -3.0;
  expected(2, 2) = 9.0;
  EXPECT_EQ((G - expected).cwiseAbs().maxCoeff(), 0.0);
}

}  // namespace
