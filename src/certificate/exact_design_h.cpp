// h(rho) of the exact design (explicit two-point solves, level sets, sweeps, and one block
// Lanczos run for all the shifts of a frontier) and omega*(rho). docs/exact-design.md.
#include "exact_design_impl.hpp"

#include "coevo/core/timer.hpp"
#include "coevo/core/validate.hpp"
#include "coevo/linalg/brent.hpp"
#include "coevo/linalg/dense_cholesky.hpp"

namespace coevo::certificate {

// h(rho) from one block Lanczos run (rho_min, frontier)

double ExactDesigner::Impl::krylov_value(double rho, int k) const {
  double g = krylov->gram_lambda_max(rho, -1.0, k);
  if (!plus_dominated) g = std::max(g, krylov->gram_lambda_max(rho, 1.0, k));
  return std::sqrt(static_cast<double>(N) * g);
}

double ExactDesigner::Impl::krylov_h(double rho) {
  Timer t;
  const double v = krylov_h_untimed(rho);
  t_krylov += t.seconds();
  return v;
}

double ExactDesigner::Impl::krylov_h_untimed(double rho) {
  if (!krylov) {
    krylov = std::make_unique<linalg::BlockLanczosQuadrature>(As, B_rows);
    krylov->extend(10);
  }
  while (true) {
    const int K = krylov->steps();
    if (K < 1) return kNaN;
    const double v = krylov_value(rho, K);
    if (!(v < kInf)) return kInf;  // rho I - T_K not positive definite: rho <= lambda_max(A)
    if (krylov->broken_down()) return v;
    const double vp = krylov_value(rho, std::max(1, K - 5));
    if (vp < kInf && std::abs(v - vp) <= s.krylov_tol * v) return v;
    if (K >= s.krylov_max_steps) return kNaN;
    krylov->extend(5);
  }
}

double ExactDesigner::Impl::h_value(double rho) {
  if (use_krylov() && rho > 0 && std::isfinite(rho)) {
    const double v = krylov_h(rho);
    if (!std::isnan(v)) return v;
  }
  return h(rho).h;
}

void ExactDesigner::Impl::finish_setup(bool have_dense) {
  Timer t;
  const Index nn = n();
  if (have_dense) {
    spec.symmetric = is_symmetric(Ad, s.symmetry_tol);
    spec.nonnegative = (Ad.array() >= 0).all();
    Mat off = Ad;
    off.diagonal().setZero();
    spec.metzler = (off.array() >= 0).all();
    if (spec.symmetric) {
      Ad = 0.5 * (Ad + Ad.transpose());
      Eigen::SelfAdjointEigenSolver<Mat> es(Ad, Eigen::EigenvaluesOnly);
      spec.lambda_min = es.eigenvalues()(0);
      spec.lambda_max = es.eigenvalues()(nn - 1);
      spec.spectral_radius = std::max(std::abs(spec.lambda_min), std::abs(spec.lambda_max));
    } else {
      Eigen::EigenSolver<Mat> es(Ad, false);
      const Eigen::VectorXcd ev = es.eigenvalues();
      std::vector<std::pair<double, double>> mod_arg;
      for (Index k = 0; k < ev.size(); ++k) mod_arg.emplace_back(std::abs(ev(k)), std::abs(std::arg(ev(k))));
      std::sort(mod_arg.begin(), mod_arg.end(), [](auto a, auto b) { return a.first > b.first; });
      spec.spectral_radius = mod_arg.empty() ? 0.0 : mod_arg.front().first;
      for (std::size_t k = 0; k < mod_arg.size() && k < 40; ++k) pole_angles.push_back(mod_arg[k].second);
    }
    spec.estimated = true;
  } else {
    // The caller (setup) has made As compressed. Exact symmetry is proven in one pass; a matrix
    // symmetric only to symmetry_tol is replaced by (A + A^T)/2 (as the dense path), since the
    // kernels read row i of A from column i.
    spec.symmetric = as_exactly_symmetric;
    if (!spec.symmetric && is_symmetric(As, s.symmetry_tol)) {
      spec.symmetric = true;
      const SpMat At = As.transpose();
      As = SpMat(0.5 * (As + At));
      As.makeCompressed();
    }
    if (!spec.symmetric)
      throw invalid_input("A (sparse) must be symmetric for the sparse exact design (n = " +
                          std::to_string(nn) + "); pass a dense A for the level-set method");
    B_rows = B;
    find_unique_columns();
    const SparseScan sc = scan_symmetric(As);
    spec.nonnegative = sc.nonnegative;
    spec.metzler = sc.metzler;
    gersh_lo = sc.lo;
    gersh_hi = sc.hi;
    // The Lanczos estimates are computed on demand (ensure_spectrum): solve(rho) above the
    // Gershgorin bound never needs them; deflated CG does.
    if (s.cg_deflation) ensure_spectrum();
  }
  if (spec.symmetric) {
    if (have_dense) {
      const auto [glo, ghi] = gershgorin(Ad);
      gersh_lo = glo;
      gersh_hi = ghi;
    }
    plus_dominated = gersh_lo >= 0.0;
    spec.lambda_min_lower = gersh_lo;
    spec.lambda_max_upper = gersh_hi;
  }
  // Theorem th:stability: Lambda(A) in B_1. Gershgorin proves it when its interval lies in
  // (-1, 1); otherwise the estimate decides (as it always did).
  if (!(spec.symmetric && !have_dense && std::max(std::abs(gersh_lo), std::abs(gersh_hi)) < 1.0)) {
    ensure_spectrum();
    validate::schur_radius(spec.spectral_radius, "A");
  }
  // Method choice.
  h_method = s.h_method;
  if (h_method == HMethod::Auto) h_method = spec.symmetric ? HMethod::TwoPoint : HMethod::LevelSet;
  if (h_method == HMethod::TwoPoint && !spec.symmetric)
    throw invalid_input("settings.h_method = two-point needs a symmetric A, but A is not symmetric");
  if (h_method != HMethod::TwoPoint && !have_dense)
    throw invalid_input("settings.h_method = " + to_string(h_method) + " needs a dense A");
  solve_method = s.solve_method;
  if (have_dense) {
    if (solve_method == SolveMethod::Auto) solve_method = SolveMethod::Dense;
    if (solve_method != SolveMethod::Dense)
      throw invalid_input("settings.solve_method = " + to_string(solve_method) + " needs a sparse A");
  } else {
    if (solve_method == SolveMethod::Dense)
      throw invalid_input("settings.solve_method = dense needs a dense A");
    if (solve_method == SolveMethod::Auto && nn > s.cholmod_analyze_max_n) solve_method = SolveMethod::BlockCg;
    if (solve_method == SolveMethod::Auto || solve_method == SolveMethod::Cholmod) {
      chol = std::make_unique<linalg::CholmodLLT>();
      const SpMat P = shifted(As, 1.0, -1.0);
      chol->analyze(P);
      predicted_fill = chol->predicted_factor_nonzeros();
      const double lower_nnz = 0.5 * (static_cast<double>(P.nonZeros()) + static_cast<double>(nn));
      const bool modest = predicted_fill <= s.fill_ratio_max * lower_nnz || predicted_fill <= 2e6;
      if (solve_method == SolveMethod::Auto) solve_method = modest ? SolveMethod::Cholmod : SolveMethod::BlockCg;
      if (solve_method == SolveMethod::BlockCg) chol.reset();
    }
  }
  check_monotone();
  spec.seconds = t.seconds();
  ready = true;
}

void ExactDesigner::Impl::check_monotone() {
  monotone = true;
  if (s.monotonicity_checks > 0) {
    double prev = 0.0;
    for (int k = 1; k <= s.monotonicity_checks; ++k) {
      const double w = static_cast<double>(k) / s.monotonicity_checks;
      const double v = w * w / eta(w);
      if (!(v > prev)) monotone = false;
      prev = v;
    }
  }
}

void ExactDesigner::Impl::ensure_spectrum() {
  if (spec.estimated) return;
  Timer t;
  const linalg::LanczosResult lz =
      linalg::lanczos_extremes(As, s.lanczos_max_iter, s.lanczos_tol, s.cg_deflation);
  v_max = lz.v_max;
  spec.lambda_max = lz.lambda_max;
  spec.lambda_min = lz.lambda_min;
  spec.lanczos_iterations = lz.iterations;
  spec.spectral_radius = std::max(std::abs(lz.lambda_max), std::abs(lz.lambda_min));
  spec.estimated = true;
  spec.lanczos_seconds = t.seconds();
  t_spectral += spec.lanczos_seconds;
}

// h(rho)

void ExactDesigner::Impl::two_point(double rho, HEvaluation& e) {
  const Index nn = n();
  e.method = HMethod::TwoPoint;
  e.solve_method = solve_method;
  e.predicted_fill = predicted_fill;
  double worst = 0.0;
  double rel = 0.0, absr = 0.0;
  bool ok = true;
  const double bn = std::max(B.norm(), 1e-300);
  const int sides = plus_dominated ? 1 : 2;
  for (int k = 0; k < sides && ok; ++k) {
    const double sign = k == 0 ? -1.0 : 1.0;  // rho I - A, rho I + A
    SideSolve& sd = side[k];
    sd.valid = false;
    if (solve_method == SolveMethod::Dense) {
      Mat P = sign * Ad;
      P.diagonal().array() += rho;
      linalg::DenseCholesky llt;
      Mat Y;
      if (!linalg::factorize_and_solve(llt, P, B, Y)) { ok = false; break; }
      sd.Y = Y;
      // |fl(R) - (B - P Y)| <= gamma_{n+2} (|B| + |P||Y|)
      sd.res_fro = (B - P * Y).norm();
      sd.res_err = gamma_k(static_cast<double>(nn) + 2.0) * (B.cwiseAbs() + P.cwiseAbs() * Y.cwiseAbs()).norm();
    } else if (solve_method == SolveMethod::Cholmod) {
      const SpMat P = shifted(As, rho, sign);
      Mat Y;
      if (!linalg::factorize_and_solve(*chol, P, B, Y)) { ok = false; break; }
      sd.Y = Y;
      const linalg::ShiftedSymmetric op(As, rho, sign);
      linalg::Block R;
      const double absn = op.residual(B_rows, sd.Y, R);
      sd.res_fro = R.norm();
      sd.res_err = gamma_k(op.max_row_terms() + 2.0) * absn;
    } else {
      const linalg::ShiftedSymmetric op(As, rho, sign);
      const bool defl = s.cg_deflation && sign < 0 && v_max.size() == nn;
      if (defl && (sd.Y.rows() != nn || sd.Y.cols() != B.cols())) sd.Y = linalg::Block::Zero(nn, B.cols());
      if (defl) {
        // Deflated CG of the top Ritz vector (the column-major kernel).
        Mat Y = sd.Y;
        const linalg::CgResult cg = linalg::block_cg(As, rho, sign, B, Y, s.cg_tol, s.cg_max_iter, v_max);
        e.iterations += cg.iterations;
        if (cg.indefinite) { ok = false; sd.Y.resize(0, 0); break; }
        sd.Y = Y;
      } else if (!unique_cols.empty() && B_unique.cols() < B.cols()) {
        // Columns of B that repeat exactly (influencers with the same followers and weights)
        // have identical CG iterates (the m recurrences do not mix): solve for one copy each.
        linalg::Block Yu;
        if (sd.Y.rows() == nn && sd.Y.cols() == B.cols()) {
          Yu.resize(nn, B_unique.cols());
          for (Index j = 0; j < B_unique.cols(); ++j) Yu.col(j) = sd.Y.col(unique_cols[static_cast<std::size_t>(j)]);
        }
        const linalg::CgResult cg = linalg::block_cg_rows(op, B_unique, Yu, s.cg_tol, s.cg_max_iter);
        e.iterations += cg.iterations;
        if (cg.indefinite) { ok = false; sd.Y.resize(0, 0); break; }
        sd.Y.resize(nn, B.cols());
        for (Index j = 0; j < B.cols(); ++j) sd.Y.col(j) = Yu.col(copy_of[static_cast<std::size_t>(j)]);
      } else {
        const linalg::CgResult cg = linalg::block_cg_rows(op, B_rows, sd.Y, s.cg_tol, s.cg_max_iter);
        e.iterations += cg.iterations;
        if (cg.indefinite) { ok = false; sd.Y.resize(0, 0); break; }
      }
      linalg::Block R;  // the true residual (the recursive one drifts)
      const double absn = op.residual(B_rows, sd.Y, R);
      sd.res_fro = R.norm();
      sd.res_err = gamma_k(op.max_row_terms() + 2.0) * absn;
    }
    sd.valid = true;
    rel = std::max(rel, sd.res_fro / bn);
    absr = std::max(absr, sd.res_fro);
    worst = std::max(worst, block_norm(sd.Y));
  }
  e.residual = rel;
  e.residual_abs = absr;
  if (!ok) {
    e.stable = false;
    e.h = e.h_lower = e.h_upper = kInf;
    last_rho = kNaN;
    return;
  }
  e.stable = true;
  e.h = std::sqrt(static_cast<double>(N)) * worst;  // ||M Bbar|| = sqrt(N) ||M B||
  e.h_lower = e.h_upper = e.h;
  last_rho = rho;
}

HEvaluation ExactDesigner::Impl::h(double rho) {
  HEvaluation e = h_untimed(rho);
  t_solves += e.seconds;
  explicit_rho = rho;
  explicit_h = e.h;
  return e;
}

HEvaluation ExactDesigner::Impl::h_untimed(double rho) {
  Timer t;
  HEvaluation e;
  e.rho = rho;
  if (!(rho > 0) || !std::isfinite(rho)) {
    e.h = e.h_lower = e.h_upper = kInf;
    e.seconds = t.seconds();
    return e;
  }
  const double sqN = std::sqrt(static_cast<double>(N));
  if (h_method == HMethod::TwoPoint) {
    two_point(rho, e);
  } else if (!(rho > spec.spectral_radius)) {
    e.method = h_method;
    e.h = e.h_lower = e.h_upper = kInf;
  } else if (h_method == HMethod::LevelSet) {
    const auto ls = detail::kyp_level_set(Ad, B, rho, s.level_set_tol, s.level_set_max_iter,
                                          s.unit_circle_tol, pole_angles);
    e.method = HMethod::LevelSet;
    e.iterations = ls.iterations;
    e.stable = true;
    e.h = sqN * ls.h;
    e.h_lower = sqN * ls.h;
    e.h_upper = sqN * ls.upper;
    if (!ls.converged) {
      // Fallback: the sweep brackets the supremum.
      const auto sw = detail::kyp_sweep(Ad, B, rho, s.sweep_points, s.sweep_max_evaluations, s.sweep_rel_gap);
      e.method = HMethod::Sweep;
      e.iterations += sw.evaluations;
      e.h_lower = sqN * std::max(sw.lower, ls.h);
      e.h_upper = sqN * sw.upper;
      e.h = e.h_lower;
    }
  } else {
    const auto sw = detail::kyp_sweep(Ad, B, rho, s.sweep_points, s.sweep_max_evaluations, s.sweep_rel_gap);
    e.method = HMethod::Sweep;
    e.iterations = sw.evaluations;
    e.stable = true;
    e.h = e.h_lower = sqN * sw.lower;
    e.h_upper = sqN * sw.upper;
  }
  e.seconds = t.seconds();
  return e;
}

// omega*(rho)

double ExactDesigner::Impl::omega_star(double hval, double scale, int* iterations) const {
  if (iterations != nullptr) *iterations = 0;
  if (!(hval < kInf)) return 0.0;
  auto f = [&](double w) { return theta_hat * w * w * hval - scale * eta(w); };
  const double f1 = f(1.0);
  if (f1 <= 0.0) return 1.0;
  double lo = 0.0, flo = f(0.0);
  double hi = 1.0, fhi = f1;
  if (!monotone) {
    // Largest grid point where the condition holds; the root is in the next grid cell.
    const int K = std::max(64, 4 * s.monotonicity_checks);
    for (int k = K - 1; k >= 0; --k) {
      const double w = static_cast<double>(k) / K;
      const double fw = f(w);
      if (fw <= 0.0) {
        lo = w;
        flo = fw;
        hi = static_cast<double>(k + 1) / K;
        fhi = f(hi);
        break;
      }
    }
  } else {
    // Constant-eta guess brackets the root quickly.
    const double g = std::sqrt(scale * eta(1.0) / (theta_hat * hval));
    if (g > 0 && g < 1) {
      const double fg = f(g);
      if (fg <= 0) { lo = g; flo = fg; } else { hi = g; fhi = fg; }
    }
  }
  double other = lo;
  int its = 0;
  const double b = linalg::brent(f, lo, hi, flo, fhi, s.root_tol * 1e-3, s.root_max_iter, &its, &other);
  if (iterations != nullptr) *iterations = its;
  // Return the end of the final bracket on the feasible side.
  const double fb = f(b);
  if (fb <= 0.0) return b;
  const double fo = f(other);
  if (fo <= 0.0) return other;
  return lo;
}

}  // namespace coevo::certificate
