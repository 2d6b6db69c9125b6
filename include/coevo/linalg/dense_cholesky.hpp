// Dense LL^T over Eigen::LLT, reporting loss of definiteness.
#pragma once
#include <Eigen/Cholesky>

#include "coevo/linalg/spd_factorization.hpp"

namespace coevo::linalg {

class DenseCholesky {
 public:
  using Matrix = Mat;
  void analyze(const Matrix& /*A*/) {}
  FactorStatus factorize(const Matrix& A) {
    m_llt.compute(A);
    return m_llt.info() == Eigen::Success ? FactorStatus::Ok : FactorStatus::NotPositiveDefinite;
  }
  void solve(const Vec& b, Vec& x) const { x = m_llt.solve(b); }
  [[nodiscard]] const Eigen::LLT<Mat>& llt() const noexcept { return m_llt; }

 private:
  Eigen::LLT<Mat> m_llt;
};

static_assert(SpdFactorization<DenseCholesky>);

/// The blocked solve of Eigen's LLT for all the right-hand sides at once.
inline void solve_block(const DenseCholesky& f, const Mat& B, Mat& Y) { Y = f.llt().solve(B); }

}  // namespace coevo::linalg
