// Step length and iterate factorisation of the IPM (detail/ipm.hpp).
#pragma once
#include "coevo/sdp/detail/ipm.hpp"

namespace coevo::sdp::detail {

template <class Scalar>
Scalar Ipm<Scalar>::max_step(const std::vector<Eigen::LLT<Mat>>& llt, const BlockMatrix& V,
                              const BlockMatrix& dV) {
  Scalar alpha = Eigen::NumTraits<Scalar>::infinity();
  for (std::size_t k = 0; k < spec.size(); ++k) {
    const Mat& d = dV.blocks[k];
    if (spec[k].kind == BlockKind::Diagonal) {
      const Mat& v = V.blocks[k];
      for (Index q = 0; q < d.rows(); ++q)
        if (d(q, 0) < 0.0) alpha = std::min(alpha, -v(q, 0) / d(q, 0));
      continue;
    }
    Mat W = d;
    llt[k].matrixL().solveInPlace(W);
    W.transposeInPlace();
    llt[k].matrixL().solveInPlace(W);
    eig.compute(W.template cast<EigScalar>(), Eigen::EigenvaluesOnly);
    const Scalar lmin = static_cast<Scalar>(eig.eigenvalues()(0));
    if (lmin < 0.0) alpha = std::min(alpha, -1.0 / lmin);
  }
  return alpha;
}

template <class Scalar>
bool Ipm<Scalar>::factor_iterates() {
  for (std::size_t k = 0; k < spec.size(); ++k) {
    if (spec[k].kind == BlockKind::Diagonal) {
      if ((X.blocks[k].array() <= 0.0).any() || (Y.blocks[k].array() <= 0.0).any()) return false;
      Xinv.blocks[k] = X.blocks[k].cwiseInverse();
      continue;
    }
    lltX[k].compute(X.blocks[k]);
    lltY[k].compute(Y.blocks[k]);
    if (lltX[k].info() != Eigen::Success || lltY[k].info() != Eigen::Success) return false;
    Xinv.blocks[k].setIdentity();
    lltX[k].solveInPlace(Xinv.blocks[k]);
    Xinv.blocks[k] = 0.5 * (Xinv.blocks[k] + Xinv.blocks[k].transpose()).eval();
  }
  return true;
}

// G_ij = <F_i, F_j>: the Schur kernels with Y = X^{-1} = I.

}  // namespace coevo::sdp::detail
