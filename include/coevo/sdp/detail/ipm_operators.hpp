// The linear operators of the IPM (detail/ipm.hpp): A(y) = sum y_i F_i, its adjoint
// (<F_i, G>)_i and <F_0, G>, from the stored nonzeros.
#pragma once
#include "coevo/sdp/detail/ipm.hpp"

namespace coevo::sdp::detail {

// ----------------------------------------------------------------------------------------------
// operators

template <class Scalar>
void Ipm<Scalar>::apply_A(const Vec& y, BlockMatrix& out) const {
  for (std::size_t k = 0; k < spec.size(); ++k) {
    Mat& B = out.blocks[k];
    B.setZero();
    if (spec[k].kind == BlockKind::Dense) {
      for (const Term& t : dense[static_cast<std::size_t>(where[k])].terms) {
        const Scalar w = y(t.con - 1);
        if (w == 0.0) continue;
        for (std::size_t e = 0; e < t.v.size(); ++e) {
          B(t.r[e], t.s[e]) += w * t.v[e];
          if (t.r[e] != t.s[e]) B(t.s[e], t.r[e]) += w * t.v[e];
        }
      }
    } else {
      const auto& L = lp[static_cast<std::size_t>(where[k])];
      for (std::size_t q = 0; q < L.at.size(); ++q)
        for (const auto& [i, v] : L.at[q]) B(static_cast<Index>(q), 0) += y(i) * v;
    }
  }
}

template <class Scalar>
void Ipm<Scalar>::adjoint(const BlockMatrix& G, Vec& out) const {
  out.setZero();
  for (std::size_t k = 0; k < spec.size(); ++k) {
    const Mat& B = G.blocks[k];
    if (spec[k].kind == BlockKind::Dense) {
      for (const Term& t : dense[static_cast<std::size_t>(where[k])].terms) {
        Scalar s = 0.0;
        for (std::size_t e = 0; e < t.v.size(); ++e) s += t.vh[e] * (B(t.r[e], t.s[e]) + B(t.s[e], t.r[e]));
        out(t.con - 1) += s;
      }
    } else {
      const auto& L = lp[static_cast<std::size_t>(where[k])];
      for (std::size_t q = 0; q < L.at.size(); ++q)
        for (const auto& [i, v] : L.at[q]) out(i) += v * B(static_cast<Index>(q), 0);
    }
  }
}

template <class Scalar>
Scalar Ipm<Scalar>::f0_dot(const BlockMatrix& G) const {
  Scalar s = 0.0;
  for (std::size_t k = 0; k < spec.size(); ++k) {
    const Mat& B = G.blocks[k];
    if (spec[k].kind == BlockKind::Dense) {
      const Term& t = dense[static_cast<std::size_t>(where[k])].f0;
      for (std::size_t e = 0; e < t.v.size(); ++e) s += t.vh[e] * (B(t.r[e], t.s[e]) + B(t.s[e], t.r[e]));
    } else {
      s += lp[static_cast<std::size_t>(where[k])].f0.dot(B.col(0));
    }
  }
  return s;
}

// M_ij = <F_i, Y F_j X^{-1}> (lower triangle), see the kernels in the file comment.

}  // namespace coevo::sdp::detail
