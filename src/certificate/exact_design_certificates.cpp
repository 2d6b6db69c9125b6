// Rigorous spectral bounds and the certificates (Riccati, frequency bound) of the exact design.
// docs/exact-design.md.
#include "exact_design_impl.hpp"

#include "coevo/core/timer.hpp"
#include "coevo/linalg/riccati.hpp"

namespace coevo::certificate {

// rigorous spectral bounds (b)

bool ExactDesigner::Impl::prove_upper(double s_try, double sign, std::string& how) {
  // sign = -1: prove s > lambda_max(A) using s I - A; sign = +1: s > lambda_max(-A).
  const Index nn = n();
  if (sign < 0 && spec.metzler && !dense) {
    const linalg::ShiftedSymmetric op(As, s_try, -1.0);
    linalg::Block x = linalg::Block::Zero(nn, 1);
    const linalg::Block ones = linalg::Block::Ones(nn, 1);
    const auto cg = linalg::block_cg_rows(op, ones, x, 1e-8, s.cg_max_iter);
    if (cg.indefinite) return false;
    // |fl(Px) - Px| <= gamma_{k+1} |P| |x| (k terms per row); one more for the diagonal's rounding.
    const bool ok = op.m_matrix_test(Vec(x.col(0)), gamma_k(op.max_row_terms() + 2.0));
    if (ok) how = "M-matrix test of s I - A (x > 0, (s I - A) x > 0)";
    return ok;
  }
  if (sign < 0 && spec.metzler && dense) {
    Mat P = -Ad;
    P.diagonal().array() += s_try;
    const Vec x = P.llt().solve(Vec::Ones(nn));
    const Vec y = P * x;
    const Vec err = P.cwiseAbs() * x.cwiseAbs();
    const double g = gamma_k(nn + 1.0);
    const bool ok = (x.array() > 0).all() && ((y - g * err).array() > 0).all();
    if (ok) { how = "M-matrix test of s I - A (x > 0, (s I - A) x > 0)"; return true; }
  }
  // Cholesky of (s I + sign A), shifted down by the rounding allowance.
  if (dense) {
    Mat P = sign * Ad;
    P.diagonal().array() += s_try;
    // one rounding per diagonal entry in forming s I -+ A (the negation is exact)
    const Mat E = Mat(P.diagonal().cwiseAbs().asDiagonal()) * (2.0 * kU);
    if (detail::proven_positive_definite(P, E)) {
      how = "Cholesky of s I -+ A (Jacobi-scaled, rounding allowance)";
      return true;
    }
    return false;
  }
  if (solve_method != SolveMethod::Cholmod) return false;
  SpMat P = shifted(As, s_try, sign);
  double trace = 0.0;
  for (Index i = 0; i < nn; ++i) trace += std::abs(P.coeff(i, i));
  const double delta = gamma_k(static_cast<double>(nn) + 1.0) * trace * 2.0;
  P = shifted(As, s_try - delta, sign);
  const bool ok = chol->factorize(P) == linalg::FactorStatus::Ok;
  if (ok) how = "CHOLMOD Cholesky of s I -+ A (shifted by the rounding allowance)";
  last_rho = kNaN;  // the factor now belongs to another matrix
  return ok;
}

ExactDesigner::Impl::SpectralBound ExactDesigner::Impl::spectral_bound(double rho) {
  SpectralBound out;
  const double glo = gersh_lo, ghi = gersh_hi;
  out.lmax_upper = ghi;
  out.lmin_lower = glo;
  std::string how_max = "Gershgorin", how_min = "Gershgorin";
  const double fr[] = {0.25, 0.5, 0.75, 0.9, 0.99};
  // The Lanczos estimates are needed only where Gershgorin does not reach below rho.
  if (ghi >= rho || (!spec.nonnegative && -glo >= rho)) ensure_spectrum();
  if (ghi >= rho && spec.lambda_max < rho) {
    for (double f : fr) {
      const double s_try = spec.lambda_max + f * (rho - spec.lambda_max);
      std::string how;
      if (prove_upper(s_try, -1.0, how)) {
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
    for (double f : fr) {
      const double s_try = -spec.lambda_min + f * (rho + spec.lambda_min);
      std::string how;
      if (prove_upper(s_try, 1.0, how)) {
        out.lmin_lower = std::max(out.lmin_lower, -s_try);
        how_min = how;
        break;
      }
    }
  }
  out.method = "lambda_max: " + how_max + "; lambda_min: " + how_min;
  return out;
}

// certificates

Mat ExactDesigner::Impl::riccati_x(const Mat& A, double rho_dare, double c, double wc, double gam) const {
  const Index nn = A.rows();
  if (!(gam > 0 && gam < 1.0)) return {};
  const double beta2 = std::sqrt(gam);  // beta^2 in (gam, 1): strict margins in both blocks
  const Mat Adisc = A / rho_dare;
  const Mat Bh = (std::sqrt(static_cast<double>(N)) * wc / rho_dare) * B;
  const Mat G0 = -(Bh * Bh.transpose()) / beta2;
  const Mat H0 = Mat::Identity(nn, nn) * (c * c * wc * wc / beta2);
  const linalg::DareResult dr = linalg::dare_doubling(Adisc, G0, H0, 100, 1e-15);
  if (!dr.converged || !dr.Y.allFinite()) return {};
  const Mat X = dr.Y / (rho_dare * rho_dare);
  return 0.5 * (X + X.transpose());
}

bool ExactDesigner::Impl::riccati_certificate(double rho, double hval, ExactResult& r) {
  const Mat A = dense ? Ad : Mat(As);
  const double margin = s.certificate_margin;
  const double wc = omega_star(hval, 1.0 - margin, nullptr);
  if (!(wc > 0)) return false;
  const double c = theta_hat / eta(wc);
  const double gam = c * wc * wc * hval;  // H-infinity level of (A/rho, wc Bbar/rho, c wc I)
  if (!(gam < 1.0)) return false;
  auto attempt = [&](double rho_dare, double gam_dare) {
    const Mat X = riccati_x(A, rho_dare, c, wc, gam_dare);
    if (X.size() == 0) return false;
    double me = kNaN;
    const bool ok = kyp_check_lmi_test(A, B, N, X, 1.0, c, wc, rho, &me, s.riccati_lmi_margin, s.riccati_safety);
    r.X = X;
    r.lambda = 1.0;
    r.lmi_max_eigenvalue = me;
    r.riccati_rho = rho_dare;
    if (ok) r.omega_certified = wc;
    return ok;
  };
  if (attempt(rho, gam)) return true;
  if (!dense) ensure_spectrum();
  const double sr = spec.spectral_radius;
  if (!(rho > sr)) return false;
  const double gam_target = std::sqrt(gam);  // in (gam, 1)
  // largest shift t (rho - sr), t = 10^-1 ... 10^-10, whose level stays below gam_target
  // (h decreasing in rho: the first t that fits is the largest)
  for (double t = 1e-1; t >= 1e-10; t *= 0.1) {
    const double rho_dare = rho - t * (rho - sr);
    if (!(rho_dare > sr && rho_dare < rho)) continue;
    const HEvaluation e = h_untimed(rho_dare);
    const double hd = e.h_upper;
    if (!(hd < kInf)) continue;
    const double gam_dare = std::max(gam, c * wc * wc * hd);
    if (!(gam_dare <= gam_target)) continue;
    return attempt(rho_dare, gam_dare);
  }
  return false;
}

bool ExactDesigner::Impl::frequency_certificate(double rho, ExactResult& r) {
  if (!spec.symmetric) return false;
  if (!(last_rho == rho)) {
    HEvaluation e;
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
  const double gap_minus = rho - sb.lmax_upper;  // <= lambda_min(rho I - A)
  const double gap_plus = rho + sb.lmin_lower;   // <= lambda_min(rho I + A)
  auto side_bound = [&](const SideSolve& sd, double gap) {
    // The true solution is Y_hat + P^{-1} R, ||P^{-1}|| <= 1 / gap; ||R|| <= ||fl(R)|| + allowance.
    const double rnorm = (sd.res_fro + sd.res_err) * (1.0 + 4.0 * kU);
    return block_norm_upper(sd.Y) + rnorm / gap;
  };
  if (!sm.valid || (!plus_dominated && !sp.valid)) return false;
  double worst = side_bound(sm, gap_minus);
  if (!plus_dominated) worst = std::max(worst, side_bound(sp, gap_plus));
  const double ub = std::sqrt(static_cast<double>(N)) * (1.0 + 4.0 * kU) * worst;
  r.h_upper = ub;
  if (plus_dominated) r.spectral_bound_method += "; z = -1 dominated (lambda_min(A) >= 0, Gershgorin)";
  // The same slack as the Riccati certificate (docs/exact-design.md section 6): the root of
  // theta_hat w^2 h_upper = (1 - certificate_margin) eta(w). The bound on h is rigorous but
  // theta_hat and eta(w) are floating-point values (SVD / eigenvalues); at the bare root (scale 1)
  // the condition held with a relative margin of ~1e-14, below their accuracy, so the certificate
  // rested on rounding (found by tests/soundness, regression test
  // Soundness.ExactFrequencyBoundKeepsCertificateMargin).
  const double wc = omega_star(ub, 1.0 - s.certificate_margin, nullptr);
  r.omega_certified = wc;
  return wc > 0;
}

}  // namespace coevo::certificate
