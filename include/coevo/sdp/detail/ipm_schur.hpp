// Schur complement assembly and factorisation of the IPM (detail/ipm.hpp): the dense (F1),
// mixed (F2), sparse (F3), low-rank and factored kernels, the diagonal-shift remedy, and the
// extended-precision (long double) matrix.
#pragma once
#include "coevo/sdp/detail/ipm.hpp"

namespace coevo::sdp::detail {

template <class Scalar>
void Ipm<Scalar>::schur() {
  M.setZero();
  for (std::size_t k = 0; k < spec.size(); ++k) {
    const Mat& Yb = Y.blocks[k];
    const Mat& Xi = Xinv.blocks[k];
    if (spec[k].kind == BlockKind::Diagonal) {
      add_lp_schur(lp[static_cast<std::size_t>(where[k])], Yb, Xi, M);
      continue;
    }
    DenseBlock& D = dense[static_cast<std::size_t>(where[k])];
    const Index n = D.n;
    Mat Yg, Tm, G;
    if (D.factored) {
      bool used = false;
      for (const Term& t : D.terms) used = used || kernel_of(t) == Kernel::Factored;
      if (used) {
        D.WV.noalias() = Yb * D.V;
        D.GY.noalias() = D.V.transpose() * D.WV;
        D.WV.noalias() = Xi * D.V;
        D.GX.noalias() = D.V.transpose() * D.WV;
      }
    }
    for (std::size_t a = 0; a < D.terms.size(); ++a) {
      const Term& tj = D.terms[a];
      const Index cj = tj.con - 1;
      const Kernel kern = kernel_of(tj);
      if (kern == Kernel::Factored) {
        // <sym(g,h), Y sym(p,q) X^{-1}> = (GY_hp GX_qg + GY_hq GX_pg + GY_gp GX_qh + GY_gq GX_ph) / 4
        const Index r = D.GY.rows();
        const Scalar* gy = D.GY.data();
        const Scalar* gx = D.GX.data();
        for (std::size_t b = a; b < D.terms.size(); ++b) {
          const Term& ti = D.terms[b];
          Scalar acc = 0.0;
          for (const FactorTerm& s : tj.ft) {
            const Scalar* yp = gy + s.a * r;  // column p of GY (= row p)
            const Scalar* yq = gy + s.b * r;
            const Scalar* xp = gx + s.a * r;
            const Scalar* xq = gx + s.b * r;
            Scalar part = 0.0;
            for (const FactorTerm& t : ti.ft)
              part += t.weight * (yp[t.b] * xq[t.a] + yq[t.b] * xp[t.a] + yp[t.a] * xq[t.b] + yq[t.a] * xp[t.b]);
            acc += s.weight * part;
          }
          const Index ci = ti.con - 1;
          M(std::max(ci, cj), std::min(ci, cj)) += 0.25 * acc;
        }
        continue;
      }
      if (kern == Kernel::LowRank) {
        // M_ij = sum_{t in i, s in j} lam_t mu_s (u_t' Y v_s) (u_t' X^{-1} v_s)
        const auto kj = static_cast<Index>(tj.idx.size());
        for (Index s = 0; s < tj.rank(); ++s) {
          auto w = D.W.col(tj.col0 + s);
          auto z = D.Z.col(tj.col0 + s);
          w.setZero();
          z.setZero();
          for (Index e = 0; e < kj; ++e) {
            const Scalar u = tj.U(e, s);
            w += u * Yb.col(tj.idx[static_cast<std::size_t>(e)]);
            z += u * Xi.col(tj.idx[static_cast<std::size_t>(e)]);
          }
        }
        Scalar gy[128], gz[128];  // k_i <= 96 for every factored term
        for (std::size_t b = a; b < D.terms.size(); ++b) {
          const Term& ti = D.terms[b];
          const auto ki = static_cast<Index>(ti.idx.size());
          const int* ix = ti.idx.data();
          Scalar acc = 0.0;
          for (Index s = 0; s < tj.rank(); ++s) {
            const Scalar* w = D.W.col(tj.col0 + s).data();
            const Scalar* z = D.Z.col(tj.col0 + s).data();
            for (Index e = 0; e < ki; ++e) {
              gy[e] = w[ix[e]];
              gz[e] = z[ix[e]];
            }
            Scalar row = 0.0;
            for (Index t = 0; t < ti.rank(); ++t) {
              const Scalar* u = ti.U.col(t).data();
              Scalar py = 0.0, pz = 0.0;
              for (Index e = 0; e < ki; ++e) {
                py += u[e] * gy[e];
                pz += u[e] * gz[e];
              }
              row += ti.lam(t) * py * pz;
            }
            acc += tj.lam(s) * row;
          }
          const Index ci = ti.con - 1;
          M(std::max(ci, cj), std::min(ci, cj)) += acc;
        }
        continue;
      }
      if (kern == Kernel::F3) {
        for (std::size_t b = a; b < D.terms.size(); ++b) {
          const Term& ti = D.terms[b];
          Scalar s = 0.0;
          for (std::size_t e = 0; e < ti.v.size(); ++e) {
            const int r = ti.r[e], q2 = ti.s[e];
            Scalar se = 0.0;
            for (std::size_t f = 0; f < tj.v.size(); ++f) {
              const int p = tj.r[f], q = tj.s[f];
              se += tj.vh[f] * (Yb(r, p) * Xi(q, q2) + Yb(r, q) * Xi(p, q2) + Yb(q2, p) * Xi(q, r) +
                                Yb(q2, q) * Xi(p, r));
            }
            s += ti.vh[e] * se;
          }
          const Index ci = ti.con - 1;
          M(std::max(ci, cj), std::min(ci, cj)) += s;
        }
        continue;
      }
      const auto kk = static_cast<Index>(tj.idx.size());
      Yg.resize(kk, n);
      Mat Xg(kk, n);
      for (Index t = 0; t < kk; ++t) {
        Yg.row(t) = Yb.row(tj.idx[static_cast<std::size_t>(t)]);
        Xg.row(t) = Xi.row(tj.idx[static_cast<std::size_t>(t)]);
      }
      Tm.noalias() = tj.fsub * Xg;  // rows idx of F_j X^{-1}
      if (kern == Kernel::F1) {
        G.noalias() = Yg.transpose() * Tm;  // Y F_j X^{-1}
        add_f1_column(D.terms, a, G, M);
      } else {
        for (std::size_t b = a; b < D.terms.size(); ++b) {
          const Term& ti = D.terms[b];
          Scalar s = 0.0;
          for (std::size_t e = 0; e < ti.v.size(); ++e)
            s += ti.vh[e] * (Yg.col(ti.r[e]).dot(Tm.col(ti.s[e])) + Yg.col(ti.s[e]).dot(Tm.col(ti.r[e])));
          const Index ci = ti.con - 1;
          M(std::max(ci, cj), std::min(ci, cj)) += s;
        }
      }
    }
  }
}

// Dense Cholesky of M. Remedy on loss of definiteness (rounding near the optimum, or linearly
// dependent F_i): shift the diagonal by delta * (1 + max_i M_ii), delta = 1e-14, 1e-12, ..., 1e-6.
template <class Scalar>
bool Ipm<Scalar>::factor_schur() {
  // (IpmPolicy: 1e-14 ... 1e-6 for Solver's run; from 1e-28 in the binary128 re-solve)
  return m == 0 || factor_shifted(M, lltM, static_cast<Scalar>(policy.schur_shift_first),
                                  static_cast<Scalar>(policy.schur_shift_last), regularisations);
}

// M_ij = <F_i, Y F_j X^{-1}> in long double (64-bit mantissa: ~3 more digits than double), with
// the F1 formula for every pair. Near the optimum of a degenerate problem (control2/3) the double
// M has entries ~1/mu and rcond ~ 1e-16..1e-18: its rounding error (~eps max M_ii |dx|) makes
// <F_i, dY> - rd as large as rd itself and iterative refinement against the true residual cannot
// converge with a double factor. The extended matrix and factor are exact to ~1e-19 max M_ii for
// the same Y and X^{-1} that form dY, so the refinement in direction() converges again.
template <class Scalar>
void Ipm<Scalar>::schur_extended() {
  ME.setZero(m, m);
  for (std::size_t k = 0; k < spec.size(); ++k) {
    const Mat& Yb = Y.blocks[k];
    const Mat& Xi = Xinv.blocks[k];
    if (spec[k].kind == BlockKind::Diagonal) {
      add_lp_schur(lp[static_cast<std::size_t>(where[k])], Yb, Xi, ME);
      continue;
    }
    const DenseBlock& D = dense[static_cast<std::size_t>(where[k])];
    const Index n = D.n;
    const MatE Ye = Yb.template cast<Extended>();
    const MatE Xe = Xi.template cast<Extended>();
    MatE Yg, Tm, G;
    for (std::size_t a = 0; a < D.terms.size(); ++a) {
      const Term& tj = D.terms[a];
      const auto kk = static_cast<Index>(tj.idx.size());
      Yg.resize(kk, n);
      MatE Xg(kk, n);
      for (Index t = 0; t < kk; ++t) {
        Yg.row(t) = Ye.row(tj.idx[static_cast<std::size_t>(t)]);
        Xg.row(t) = Xe.row(tj.idx[static_cast<std::size_t>(t)]);
      }
      Tm.noalias() = tj.fsub.template cast<Extended>() * Xg;
      G.noalias() = Yg.transpose() * Tm;  // Y F_j X^{-1}
      add_f1_column(D.terms, a, G, ME);
    }
  }
}

// The same remedy in long double, from delta = 1e-18 (6 shifts up to 1e-8).
template <class Scalar>
bool Ipm<Scalar>::factor_schur_extended() {
  return m == 0 || factor_shifted(ME, lltME, 1e-18L, 1e-8L, regularisations);
}

// HKM direction for target sigma_mu; with corrector, the Mehrotra term dY_a dX_a is included.

}  // namespace coevo::sdp::detail
