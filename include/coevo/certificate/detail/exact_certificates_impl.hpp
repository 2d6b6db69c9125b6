// Rigorous spectral bounds and the certificates of the exact design (detail/exact_engine.hpp):
// (a) X from the bounded-real Riccati equation, eq:LMI_test proven by Cholesky; (b) rigorous
// upper bounds on h(rho) and the spectral radius. docs/exact-design.md section 6.
#pragma once
#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <string>

#include "coevo/certificate/detail/exact_engine.hpp"
#include "coevo/certificate/detail/exact_lmi_test_impl.hpp"
#include "coevo/linalg/block_cg.hpp"
#include "coevo/linalg/riccati.hpp"
#include "coevo/linalg/rounding.hpp"

namespace coevo::certificate::detail {

// ---- rigorous spectral bounds (b) ---------------------------------------------------------

template <typename S>
bool ExactEngine<S>::prove_upper(S s_try, S sign, std::string& how) {
  // sign = -1: prove s > lambda_max(A) using s I - A; sign = +1: s > lambda_max(-A).
  const Index nn = n();
  const char* m_matrix = "M-matrix test of s I - A (x > 0, (s I - A) x > 0)";
  if constexpr (kSparse) {
    if (sign < 0 && spec.metzler && !dense) {
      const linalg::ShiftedSymmetric op(As, s_try, -1.0);
      linalg::Block x = linalg::Block::Zero(nn, 1);
      const linalg::Block ones = linalg::Block::Ones(nn, 1);
      const auto cg = linalg::block_cg_rows(op, ones, x, 1e-8, s.cg_max_iter);
      if (cg.indefinite) return false;
      // |fl(Px) - Px| <= gamma_{k+1} |P| |x| (k terms per row); one more for the diagonal's rounding.
      const bool ok = op.m_matrix_test(Vec(x.col(0)), linalg::gamma_k(op.max_row_terms() + 2.0));
      if (ok) how = m_matrix;
      return ok;
    }
  }
  if (sign < 0 && spec.metzler && dense) {
    M P = -Ad;
    P.diagonal().array() += s_try;
    const V x = P.llt().solve(V::Ones(nn));
    const V y = P * x;
    const V err = P.cwiseAbs() * x.cwiseAbs();
    const S g = linalg::gamma_k_of<S>(static_cast<S>(nn) + S(1));
    const bool ok = (x.array() > S(0)).all() && ((y - g * err).array() > S(0)).all();
    if (ok) { how = m_matrix; return true; }
  }
  // Cholesky of (s I + sign A), shifted down by the rounding allowance.
  if (dense) {
    M P = sign * Ad;
    P.diagonal().array() += s_try;
    // one rounding per diagonal entry in forming s I -+ A (the negation is exact)
    const M E = M(P.diagonal().cwiseAbs().asDiagonal()) * (S(2) * kU);
    if (proven_positive_definite<S>(P, E)) {
      how = "Cholesky of s I -+ A (Jacobi-scaled, rounding allowance)";
      return true;
    }
    return false;
  }
  if constexpr (kSparse) {
    if (solve_method != SolveMethod::Cholmod) return false;
    SpMat P = shifted(As, s_try, sign);
    double trace = 0.0;
    for (Index i = 0; i < nn; ++i) trace += std::abs(P.coeff(i, i));
    const double delta = linalg::gamma_k(static_cast<double>(nn) + 1.0) * trace * 2.0;
    P = shifted(As, s_try - delta, sign);
    const bool ok = chol->factorize(P) == linalg::FactorStatus::Ok;
    if (ok) how = "CHOLMOD Cholesky of s I -+ A (shifted by the rounding allowance)";
    last_rho = kNaN;  // the factor now belongs to another matrix
    return ok;
  }
  return false;
}

template <typename S>
typename ExactEngine<S>::SpectralBound ExactEngine<S>::spectral_bound(S rho) {
  SpectralBound out;
  const S glo = gersh_lo, ghi = gersh_hi;
  out.lmax_upper = ghi;
  out.lmin_lower = glo;
  std::string how_max = "Gershgorin", how_min = "Gershgorin";
  const S fr[] = {S(0.25), S(0.5), S(0.75), S(0.9), S(0.99)};
  // The Lanczos estimates are needed only where Gershgorin does not reach below rho.
  if (ghi >= rho || (!spec.nonnegative && -glo >= rho)) ensure_spectrum();
  if (ghi >= rho && spec.lambda_max < rho) {
    for (S f : fr) {
      const S s_try = spec.lambda_max + f * (rho - spec.lambda_max);
      std::string how;
      if (prove_upper(s_try, S(-1), how)) {
        out.lmax_upper = std::min(out.lmax_upper, s_try);
        how_max = how;
        break;
      }
    }
  }
  if (spec.nonnegative) {
    // Perron-Frobenius: |lambda| <= lambda_max for a symmetric nonnegative matrix.
    out.lmin_lower = std::max(out.lmin_lower, -out.lmax_upper);
    how_min = "Perron-Frobenius (A >= 0)";
  } else if (-glo >= rho && -spec.lambda_min < rho) {
    for (S f : fr) {
      const S s_try = -spec.lambda_min + f * (rho + spec.lambda_min);
      std::string how;
      if (prove_upper(s_try, S(1), how)) {
        out.lmin_lower = std::max(out.lmin_lower, -s_try);
        how_min = how;
        break;
      }
    }
  }
  out.method = "lambda_max: " + how_max + "; lambda_min: " + how_min;
  return out;
}

// ---- certificates ---------------------------------------------------------------------------

template <typename S>
MatX<S> ExactEngine<S>::riccati_x(const M& A, S rho_dare, S c, S wc, S gam) const {
  const Index nn = A.rows();
  if (!(gam > S(0) && gam < S(1))) return {};
  const S beta2 = std::sqrt(gam);  // beta^2 in (gam, 1): strict margins in both blocks
  const M Adisc = A / rho_dare;
  const M Bh = (std::sqrt(static_cast<S>(N)) * wc / rho_dare) * B;
  const M G0 = -(Bh * Bh.transpose()) / beta2;
  const M H0 = M::Identity(nn, nn) * (c * c * wc * wc / beta2);
  const auto dr = linalg::dare_doubling<S>(Adisc, G0, H0, 100, S(1e-15));
  if (!dr.converged || !dr.Y.allFinite()) return {};
  const M X = dr.Y / (rho_dare * rho_dare);
  return S(0.5) * (X + X.transpose());
}

template <typename S>
bool ExactEngine<S>::riccati_certificate(S rho, S hval, BasicExactResult<S>& r) {
  M A;
  if constexpr (kSparse) A = dense ? Ad : Mat(As);
  else A = Ad;
  const S margin = static_cast<S>(s.certificate_margin);
  const S wc = omega_star(hval, S(1) - margin, nullptr);
  if (!(wc > S(0))) return false;
  const S c = theta_hat / eta(wc);
  const S gam = c * wc * wc * hval;  // H-infinity level of (A/rho, wc Bbar/rho, c wc I)
  if (!(gam < S(1))) return false;
  auto attempt = [&](S rho_dare, S gam_dare) {
    const M X = riccati_x(A, rho_dare, c, wc, gam_dare);
    if (X.size() == 0) return false;
    S me = kNaN;
    const bool ok = kyp_check_lmi_test<S>(A, B, N, X, S(1), c, wc, rho, &me, static_cast<S>(s.riccati_lmi_margin),
                                          static_cast<S>(s.riccati_safety));
    r.X = X;
    r.lambda = 1;
    r.lmi_max_eigenvalue = me;
    r.riccati_rho = rho_dare;
    if (ok) r.omega_certified = wc;
    return ok;
  };
  if (attempt(rho, gam)) return true;
  if (!dense) ensure_spectrum();
  const S sr = spec.spectral_radius;
  if (!(rho > sr)) return false;
  const S gam_target = std::sqrt(gam);  // in (gam, 1)
  // largest shift t (rho - sr), t = 10^-1 ... 10^-10, whose level stays below gam_target
  // (h decreasing in rho: the first t that fits is the largest)
  for (S t = S(1e-1); t >= S(1e-10); t *= S(0.1)) {
    const S rho_dare = rho - t * (rho - sr);
    if (!(rho_dare > sr && rho_dare < rho)) continue;
    const BasicHEvaluation<S> e = h_untimed(rho_dare);
    const S hd = e.h_upper;
    if (!(hd < kInf)) continue;
    const S gam_dare = std::max(gam, c * wc * wc * hd);
    if (!(gam_dare <= gam_target)) continue;
    return attempt(rho_dare, gam_dare);
  }
  return false;
}

template <typename S>
bool ExactEngine<S>::frequency_certificate(S rho, BasicExactResult<S>& r) {
  if (!spec.symmetric) return false;
  if (!(last_rho == rho)) {
    BasicHEvaluation<S> e;
    two_point(rho, e);
    if (!e.stable) return false;
  }
  // The solves and their residual norms are kept before the spectral proofs (which may reuse
  // the CHOLMOD factor).
  const SideSolve sm = side[0];
  const SideSolve sp = plus_dominated ? SideSolve{} : side[1];
  const SpectralBound sb = spectral_bound(rho);
  r.spectral_bound_method = sb.method;
  r.spectral_radius_upper = std::max(sb.lmax_upper, -sb.lmin_lower);
  if (!(rho > r.spectral_radius_upper)) return false;
  const S gap_minus = rho - sb.lmax_upper;  // <= lambda_min(rho I - A)
  const S gap_plus = rho + sb.lmin_lower;   // <= lambda_min(rho I + A)
  auto side_bound = [&](const SideSolve& sd, S gap) {
    // The true solution is Y_hat + P^{-1} R, ||P^{-1}|| <= 1 / gap; ||R|| <= ||fl(R)|| + allowance.
    const S rnorm = (sd.res_fro + sd.res_err) * (S(1) + S(4) * kU);
    return block_norm_upper<S>(sd.Y) + rnorm / gap;
  };
  if (!sm.valid || (!plus_dominated && !sp.valid)) return false;
  S worst = side_bound(sm, gap_minus);
  if (!plus_dominated) worst = std::max(worst, side_bound(sp, gap_plus));
  const S ub = std::sqrt(static_cast<S>(N)) * (S(1) + S(4) * kU) * worst;
  r.h_upper = ub;
  if (plus_dominated) r.spectral_bound_method += "; z = -1 dominated (lambda_min(A) >= 0, Gershgorin)";
  // The same slack as the Riccati certificate (docs/exact-design.md section 6): the root of
  // theta_hat w^2 h_upper = (1 - certificate_margin) eta(w). The bound on h is rigorous but
  // theta_hat and eta(w) are floating-point values (SVD / eigenvalues); at the bare root (scale 1)
  // the condition held with a relative margin of ~1e-14, below their accuracy, so the certificate
  // rested on rounding (found by tests/soundness, regression test
  // Soundness.ExactFrequencyBoundKeepsCertificateMargin).
  const S wc = omega_star(ub, S(1) - static_cast<S>(s.certificate_margin), nullptr);
  r.omega_certified = wc;
  return wc > S(0);
}

}  // namespace coevo::certificate::detail
