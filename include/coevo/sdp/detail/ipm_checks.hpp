// Corrections and certificates of the IPM (detail/ipm.hpp): the Gram matrix, the dual
// projection onto <F_i, Y> = c_i, and the polish of a Farkas certificate.
#pragma once
#include "coevo/sdp/detail/ipm.hpp"

namespace coevo::sdp::detail {

template <class Scalar>
void Ipm<Scalar>::build_gram() {
  gram_built = true;
  if (m == 0) return;
  BlockMatrix saveY = Y, saveXi = Xinv;
  for (std::size_t k = 0; k < spec.size(); ++k) {
    if (spec[k].kind == BlockKind::Dense) {
      Y.blocks[k].setIdentity();
      Xinv.blocks[k].setIdentity();
    } else {
      Y.blocks[k].setOnes();
      Xinv.blocks[k].setOnes();
    }
  }
  schur();
  lltG.compute(M);
  gram_ok = lltG.info() == Eigen::Success && lltG.rcond() > 1e-12;
  Y = std::move(saveY);
  Xinv = std::move(saveXi);
}

// Dual projection: Y <- Y + sum_j z_j F_j with G z = rd, the least-squares correction that makes
// <F_i, Y> = c_i hold to rounding; accepted only if Y stays positive definite (Cholesky).
// Forming dY from dX loses digits near the optimum (entries of X^{-1} grow like 1/mu and
// cancel), so the dual residual can stall above eps_feas although the iterates are optimal.
// Farkas certificate of (P) infeasibility from a diverging Y: Yc = Y / <F_0, Y> has <F_0, Yc> = 1
// and small r = (<F_i, Yc>)_i. Remove r by the weighted projection Yc <- Yc + Yc S Yc,
// S = sum z_j F_j, <F_i, Yc F_j Yc> z = -r (the correction stays in range(Yc), so Yc stays
// positive definite for small z; checked by Cholesky). <F_0, Yc> changes by <F_0, Yc S Yc> and is
// renormalised. Returns ||r|| of the result (the input's if no step was accepted).
template <class Scalar>
Scalar Ipm<Scalar>::polish_primal_certificate(BlockMatrix& Yc) {
  Vec r(m), r2(m);
  adjoint(Yc, r);
  Scalar best = r.norm();
  if (m == 0) return best;
  BlockMatrix saveY = Y, saveXi = Xinv;
  Y = Yc;
  Xinv = Yc;
  BlockMatrix cand = Yc;
  Eigen::LLT<Mat> test;
  for (int pass = 0; pass < 3 && best > 0.0; ++pass) {
    schur();
    lltG.compute(M);
    if (lltG.info() != Eigen::Success) break;
    const Vec z = lltG.solve(-r);
    apply_A(z, tmp);
    bool pd = true;
    for (std::size_t k = 0; k < spec.size() && pd; ++k) {
      if (spec[k].kind == BlockKind::Diagonal) {
        cand.blocks[k] = Yc.blocks[k].array() + Yc.blocks[k].array().square() * tmp.blocks[k].array();
        pd = (cand.blocks[k].array() > 0.0).all();
      } else {
        cand.blocks[k] = Yc.blocks[k];
        cand.blocks[k].noalias() += Yc.blocks[k] * tmp.blocks[k] * Yc.blocks[k];
        cand.blocks[k] = 0.5 * (cand.blocks[k] + cand.blocks[k].transpose()).eval();
        test.compute(cand.blocks[k]);
        pd = test.info() == Eigen::Success;
      }
    }
    if (!pd) break;
    const Scalar f0 = f0_dot(cand);
    if (!(f0 > 0.0)) break;
    for (auto& B : cand.blocks) B /= f0;
    adjoint(cand, r2);
    if (!(r2.norm() < best)) break;
    best = r2.norm();
    r = r2;
    std::swap(Yc, cand);
    Y = Yc;
    Xinv = Yc;
  }
  Y = std::move(saveY);
  Xinv = std::move(saveXi);
  return best;
}

template <class Scalar>
bool Ipm<Scalar>::project_dual() {
  // Weighted projection: Y <- Y + Y S Y with S = sum_j z_j F_j and M'_ij = <F_i, Y F_j Y>,
  // M' z = rd. The correction lies in the range of Y, so Y + Y S Y = Y^{1/2}(I + Y^{1/2} S Y^{1/2})Y^{1/2}
  // stays positive definite for small z (checked by Cholesky; rejected otherwise).
  if (m == 0) return false;
  BlockMatrix saveXi = Xinv;
  Xinv = Y;
  schur();
  Xinv = std::move(saveXi);
  lltG.compute(M);
  if (lltG.info() != Eigen::Success) return false;
  Vec z = lltG.solve(rd);
  for (int ref = 0; ref < 2; ++ref) {
    Vec r = rd;
    r.noalias() -= M.template selfadjointView<Eigen::Lower>() * z;
    z += lltG.solve(r);
  }
  apply_A(z, tmp);
  Eigen::LLT<Mat> test;
  for (std::size_t k = 0; k < spec.size(); ++k) {
    if (spec[k].kind == BlockKind::Diagonal) {
      tmp2.blocks[k] = Y.blocks[k].array() + Y.blocks[k].array().square() * tmp.blocks[k].array();
      if ((tmp2.blocks[k].array() <= 0.0).any()) return false;
    } else {
      tmp2.blocks[k] = Y.blocks[k];
      tmp2.blocks[k].noalias() += Y.blocks[k] * tmp.blocks[k] * Y.blocks[k];
      tmp2.blocks[k] = 0.5 * (tmp2.blocks[k] + tmp2.blocks[k].transpose()).eval();
      test.compute(tmp2.blocks[k]);
      if (test.info() != Eigen::Success) return false;
    }
  }
  // keep the projection only if it really reduces the dual residual
  Vec Aty2(m);
  adjoint(tmp2, Aty2);
  if ((c - Aty2).norm() >= 0.5 * rd.norm()) return false;
  std::swap(Y, tmp2);
  return factor_iterates();
}

}  // namespace coevo::sdp::detail
