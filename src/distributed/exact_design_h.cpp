// The distributed designer's h(rho), spectrum and frequency certificate (docs/distributed.md,
// docs/exact-design.md); the public methods are in exact_design.cpp.
#include <cstdint>
#include <sstream>
#include <utility>

#include "exact_design_impl.hpp"
#include "coevo/core/errors.hpp"
#include "coevo/core/timer.hpp"

namespace coevo::distributed {

void DistributedDesigner::Impl::scan() {
  // Sign pattern and Gershgorin interval of the local rows, then reductions (as
  // certificate::ExactDesigner's one-pass scan, with the same rounding allowance).
  const RowRange rr = net->rows();
  const double g = gamma_k(static_cast<double>(n()) + 1.0);
  double lo = kInf, hi = -kInf;
  int nonneg = 1, metz = 1;
  for (Index i = rr.begin; i < rr.end; ++i) {
    PetscInt nc = 0;
    const PetscInt* c = nullptr;
    const PetscScalar* v = nullptr;
    check(MatGetRow(net->A(), static_cast<PetscInt>(i), &nc, &c, &v), "MatGetRow");
    double d = 0.0, rad = 0.0;
    for (PetscInt k = 0; k < nc; ++k) {
      if (c[k] == i) {
        d += v[k];
      } else {
        rad += std::abs(v[k]);
        if (v[k] < 0) metz = 0;
      }
      if (v[k] < 0) nonneg = 0;
    }
    check(MatRestoreRow(net->A(), static_cast<PetscInt>(i), &nc, &c, &v), "MatRestoreRow");
    lo = std::min(lo, d - rad - g * (std::abs(d) + rad));
    hi = std::max(hi, d + rad + g * (std::abs(d) + rad));
  }
  double ext[2] = {-lo, hi}, gext[2];
  MPI_Allreduce(ext, gext, 2, MPI_DOUBLE, MPI_MAX, comm());
  int flags[2] = {nonneg, metz}, gflags[2];
  MPI_Allreduce(flags, gflags, 2, MPI_INT, MPI_MIN, comm());
  gersh_lo = -gext[0];
  gersh_hi = gext[1];
  spec.nonnegative = gflags[0] != 0;
  spec.metzler = gflags[1] != 0;
  spec.lambda_min_lower = gersh_lo;
  spec.lambda_max_upper = gersh_hi;
  plus_dominated = gersh_lo >= 0.0;
}

namespace {

/// A start-vector entry from the original row index (the same vector for every P and partition):
/// splitmix64 of the index mapped to [-1, 1).
double start_entry(std::uint64_t i) {
  std::uint64_t z = i + 0x9E3779B97F4A7C15ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  z ^= z >> 31;
  return static_cast<double>(z >> 11) * 0x1.0p-52 - 1.0;
}

}  // namespace

bool DistributedDesigner::Impl::lanczos(bool need_max, bool need_min, double vals[2], int& steps) {
  // Symmetric Lanczos without reorthogonalisation (three vectors, one product and two reductions
  // per step), one run for both ends. Loss of orthogonality only adds copies of converged Ritz
  // values (Paige); a Ritz value theta_j with beta_k |s_kj| <= eps_tol |theta_j| has an eigenvalue
  // of A within that distance, the same residual test as SLEPc's EPS_CONV_REL.
  // Start: a Metzler A has a Perron eigenvector >= 0 for lambda_max, so a positive vector (1) has
  // a large component along it; a pseudo-random vector for lambda_min.
  const RowRange rr = net->rows();
  const auto& orig = net->original_rows();
  VecHandle v, vp, w;
  check(MatCreateVecs(net->A(), v.out(), w.out()), "MatCreateVecs");
  check(VecDuplicate(v.get(), vp.out()), "VecDuplicate");
  {
    PetscScalar* x = nullptr;
    check(VecGetArray(v.get(), &x), "VecGetArray");
    const bool ones = need_max && spec.metzler;
    for (Index k = 0; k < rr.size(); ++k) {
      const auto gi = static_cast<std::uint64_t>(orig.empty() ? rr.begin + k : orig[static_cast<std::size_t>(k)]);
      x[k] = (ones ? 1.0 : 0.0) + (need_min || !ones ? start_entry(gi) : 0.0);
    }
    check(VecRestoreArray(v.get(), &x), "VecRestoreArray");
  }
  PetscReal nv = 0;
  check(VecNormalize(v.get(), &nv), "VecNormalize");
  if (!(nv > 0)) return false;
  check(VecSet(vp.get(), 0.0), "VecSet");
  std::vector<double> alpha, beta;  // T = tridiag(beta, alpha, beta)
  const double anorm = std::max(std::abs(gersh_lo), std::abs(gersh_hi));
  steps = 0;
  for (int k = 0; k < s.eps_max_iter; ++k) {
    check(MatMult(net->A(), v.get(), w.get()), "MatMult");
    ++steps;
    if (k > 0) check(VecAXPY(w.get(), -beta.back(), vp.get()), "VecAXPY");
    PetscScalar a = 0;
    check(VecDot(w.get(), v.get(), &a), "VecDot");
    check(VecAXPY(w.get(), -a, v.get()), "VecAXPY");
    PetscReal bn = 0;
    check(VecNorm(w.get(), NORM_2, &bn), "VecNorm");
    alpha.push_back(a);
    const bool invariant = !(bn > 64.0 * kU * anorm);  // breakdown: an invariant Krylov subspace
    const int kk = k + 1;
    if (invariant || kk % 4 == 0 || kk == s.eps_max_iter) {
      Eigen::Map<const coevo::Vec> d(alpha.data(), kk);
      Eigen::Map<const coevo::Vec> e(beta.data(), kk - 1);
      Eigen::SelfAdjointEigenSolver<coevo::Mat> es;
      es.computeFromTridiagonal(d, e, Eigen::ComputeEigenvectors);
      if (es.info() != Eigen::Success) return false;
      const double bk = invariant ? 0.0 : bn;
      auto converged = [&](Index j) {
        const double th = es.eigenvalues()(j);
        return bk * std::abs(es.eigenvectors()(kk - 1, j)) <= s.eps_tol * std::abs(th);
      };
      const bool ok_max = !need_max || converged(kk - 1), ok_min = !need_min || converged(0);
      if (ok_max && ok_min) {
        vals[0] = need_max ? es.eigenvalues()(kk - 1) : kNaN;
        vals[1] = need_min ? es.eigenvalues()(0) : kNaN;
        // a pseudo-random start at breakdown may have missed an end: only the positive start for a
        // Metzler lambda_max is safe there (a positive eigenvector's eigenvalue is lambda_max)
        return !invariant || (need_max && spec.metzler && !need_min) || kk == static_cast<int>(n());
      }
      if (invariant) return false;
    }
    beta.push_back(bn);
    check(VecScale(w.get(), 1.0 / bn), "VecScale");
    // (vp, v, w) <- (v, w, vp)
    std::swap(vp, v);
    std::swap(v, w);
  }
  return false;
}

void DistributedDesigner::Impl::ensure_spectrum() {
  if (spec.estimated) return;
  Timer t;
  double vals[2] = {kNaN, kNaN};
  int its_total = 0;
  // Gershgorin proves the sign of the spectrum (lambda_min >= 0, or lambda_max <= 0): then the
  // spectral radius is the other end and only that one is needed (the other stays NaN)
  const bool need_max = !(gersh_hi <= 0.0), need_min = !(gersh_lo >= 0.0);
  bool done = false;
  if (s.eigen == "lanczos") {
    EventScope e(events().lanczos);
    done = lanczos(need_max, need_min, vals, its_total);
    if (!done) vals[0] = vals[1] = kNaN;
  }
  for (int k = 0; k < 2 && !done; ++k) {
    if ((k == 0 && !need_max) || (k == 1 && !need_min)) continue;
    Handle<EPS, EPSDestroy> eps;
    check(EPSCreate(comm(), eps.out()), "EPSCreate");
    check(EPSSetOperators(eps.get(), net->A(), nullptr), "EPSSetOperators");
    check(EPSSetProblemType(eps.get(), EPS_HEP), "EPSSetProblemType");
    check(EPSSetWhichEigenpairs(eps.get(), k == 0 ? EPS_LARGEST_REAL : EPS_SMALLEST_REAL), "EPSSetWhichEigenpairs");
    check(EPSSetTolerances(eps.get(), s.eps_tol, s.eps_max_iter), "EPSSetTolerances");
    check(EPSSetDimensions(eps.get(), 1, PETSC_DEFAULT, PETSC_DEFAULT), "EPSSetDimensions");
    check(EPSSetFromOptions(eps.get()), "EPSSetFromOptions");  // -eps_ncv, -eps_type, ... on the command line
    check(EPSSolve(eps.get()), "EPSSolve");
    PetscInt nconv = 0, its = 0;
    check(EPSGetConverged(eps.get(), &nconv), "EPSGetConverged");
    check(EPSGetIterationNumber(eps.get(), &its), "EPSGetIterationNumber");
    its_total += static_cast<int>(its);
    if (nconv < 1) throw petsc_error("SLEPc EPS: no eigenvalue of A converged (eps_max_iter = " + std::to_string(s.eps_max_iter) + ")");
    PetscScalar re = 0, im = 0;
    check(EPSGetEigenvalue(eps.get(), 0, &re, &im), "EPSGetEigenvalue");
    vals[k] = re;
  }
  spec.lambda_max = vals[0];
  spec.lambda_min = vals[1];
  spec.spectral_radius = !need_min ? std::abs(vals[0]) : !need_max ? std::abs(vals[1])
                                                                   : std::max(std::abs(vals[0]), std::abs(vals[1]));
  spec.lanczos_iterations = its_total;
  spec.estimated = true;
  spec.lanczos_seconds = t.seconds();
}

void DistributedDesigner::Impl::set_scalar() {
  // 1 x 1 zero A and a 1 x m B of ones: only theta_hat, eta, N and the monotonicity grid matter
  // for omega_star_from_h (the same code as the one-process design).
  certificate::ExactSettings es;
  es.monotonicity_checks = s.monotonicity_checks;
  es.root_tol = s.root_tol;
  es.root_max_iter = s.root_max_iter;
  es.certify = false;
  scalar = certificate::ExactDesigner(es);
  scalar.setup(coevo::Mat::Zero(1, 1), coevo::Mat::Ones(1, m()), N, theta, eta);
}

void DistributedDesigner::Impl::two_point(double rho, HEvaluation& e) {
  e.method = HMethod::TwoPoint;
  e.solve_method = certificate::SolveMethod::BlockCg;
  const int sides = plus_dominated ? 1 : 2;
  double worst = 0.0, rel = 0.0, absr = 0.0;
  bool ok = true;
  const double bn = std::max(b_fro, 1e-300);
  for (int k = 0; k < sides && ok; ++k) {
    const double sign = k == 0 ? -1.0 : 1.0;  // rho I - A, rho I + A
    Side& sd = side[k];
    sd.valid = false;
    check(MatCopy(net->A(), P.get(), SAME_NONZERO_PATTERN), "MatCopy");
    check(MatScale(P.get(), sign), "MatScale");
    check(MatShift(P.get(), rho), "MatShift");
    check(KSPSetOperators(ksp.get(), P.get(), P.get()), "KSPSetOperators");
    if (sd.y.size() != static_cast<std::size_t>(m())) {
      sd.y.clear();
      for (Index j = 0; j < m(); ++j) {
        VecHandle v;
        check(VecDuplicate(b[0].get(), v.out()), "VecDuplicate");
        check(VecSet(v.get(), 0.0), "VecSet");
        sd.y.push_back(std::move(v));
      }
    }
    if (s.h_solver == "block-cg") {
      const int got = block_cg(k, rho, e);  // 1 solved, 0 lost rank (sd.y = its iterate), -1 indefinite
      if (got < 0) {
        ok = false;
        break;
      }
      if (got > 0) {
        rel = std::max(rel, sd.res_fro / bn);
        absr = std::max(absr, sd.res_fro);
        worst = std::max(worst, std::sqrt(lambda_max_psd(sd.gram)));
        continue;
      }
    }
    VecHandle r, t, ay;
    check(VecDuplicate(b[0].get(), r.out()), "VecDuplicate");
    check(VecDuplicate(b[0].get(), t.out()), "VecDuplicate");
    check(VecDuplicate(b[0].get(), ay.out()), "VecDuplicate");
    double res2 = 0.0, abs2 = 0.0;
    for (Index j = 0; j < m() && ok; ++j) {
      check(KSPSolve(ksp.get(), b[static_cast<std::size_t>(j)].get(), sd.y[static_cast<std::size_t>(j)].get()), "KSPSolve");
      KSPConvergedReason reason;
      PetscInt its = 0;
      check(KSPGetConvergedReason(ksp.get(), &reason), "KSPGetConvergedReason");
      check(KSPGetIterationNumber(ksp.get(), &its), "KSPGetIterationNumber");
      e.iterations += static_cast<int>(its);
      if (reason == KSP_DIVERGED_INDEFINITE_MAT || reason == KSP_DIVERGED_INDEFINITE_PC) {
        ok = false;
        break;
      }
      if (reason < 0)
        throw petsc_error("KSP (CG) did not converge for column " + std::to_string(j) + " at rho = " +
                          std::to_string(rho) + " (reason " + std::to_string(static_cast<int>(reason)) +
                          "): raise cg_max_iter");
      // the true residual R = B - P Y (the recursive one drifts) and its rounding allowance:
      // |fl(R) - R| <= gamma_{k+3} (|B| + |P| |Y|) <= gamma_{k+3} (|B| + rho |Y| + |A| |Y|)
      PVec yj = sd.y[static_cast<std::size_t>(j)].get(), bj = b[static_cast<std::size_t>(j)].get();
      check(MatMult(P.get(), yj, t.get()), "MatMult");
      check(VecWAXPY(r.get(), -1.0, t.get(), bj), "VecWAXPY");
      PetscReal rn = 0;
      check(VecNorm(r.get(), NORM_2, &rn), "VecNorm");
      res2 += rn * rn;
      check(VecCopy(yj, t.get()), "VecCopy");
      check(VecAbs(t.get()), "VecAbs");
      check(MatMult(net->abs_A(), t.get(), ay.get()), "MatMult");
      check(VecAXPY(ay.get(), std::abs(rho), t.get()), "VecAXPY");
      check(VecCopy(bj, t.get()), "VecCopy");
      check(VecAbs(t.get()), "VecAbs");
      check(VecAXPY(ay.get(), 1.0, t.get()), "VecAXPY");
      PetscReal an = 0;
      check(VecNorm(ay.get(), NORM_2, &an), "VecNorm");
      abs2 += an * an;
    }
    if (!ok) break;
    // Gram matrix of the m solutions: m VecMDot reductions
    sd.gram.resize(m(), m());
    std::vector<PVec> ys;
    for (auto& v : sd.y) ys.push_back(v.get());
    std::vector<PetscScalar> dots(static_cast<std::size_t>(m()));
    for (Index j = 0; j < m(); ++j) {
      check(VecMDot(ys[static_cast<std::size_t>(j)], static_cast<PetscInt>(m()), ys.data(), dots.data()), "VecMDot");
      for (Index i = 0; i < m(); ++i) sd.gram(j, i) = dots[static_cast<std::size_t>(i)];
    }
    sd.gram = 0.5 * (sd.gram + sd.gram.transpose()).eval();
    sd.y_fro2 = sd.gram.trace();
    sd.res_fro = std::sqrt(res2);
    sd.res_err = gamma_k(static_cast<double>(net->max_row_terms()) + 3.0) * std::sqrt(abs2);
    sd.valid = true;
    rel = std::max(rel, sd.res_fro / bn);
    absr = std::max(absr, sd.res_fro);
    worst = std::max(worst, std::sqrt(lambda_max_psd(sd.gram)));
  }
  e.residual = rel;
  e.residual_abs = absr;
  if (!ok) {
    e.stable = false;
    e.h = e.h_lower = e.h_upper = kInf;
    last_rho = kNaN;
    for (auto& sd : side) {  // no warm start from an indefinite run
      sd.y.clear();
      sd.y_local.resize(0, 0);
    }
    return;
  }
  e.stable = true;
  e.h = std::sqrt(static_cast<double>(N)) * worst;  // ||M Bbar|| = sqrt(N) ||M B||
  e.h_lower = e.h_upper = e.h;
  last_rho = rho;
}

int DistributedDesigner::Impl::block_cg(int k, double rho, HEvaluation& e) {
  // Breakdown-free block CG (Ji and Li) for P Y = B, P = rho I -+ A (the current operator),
  // Jacobi-preconditioned: Z = D^{-1} R, S = orth(Z - S (S^T Q)^{-1} Q^T Z) (rank-revealing, so
  // dependent or converged columns drop out), Q = P S (one MatMatMult, MPIAIJ x MPIDense),
  // alpha = (S^T Q)^{-1} S^T R, Y += S alpha, R -= Q alpha; three MPI_Allreduce of m x m blocks
  // per iteration. Stops when every ||r_j|| <= cg_tol ||b_j|| (as the KSP path). S^T Q with a
  // negative eigenvalue: P is indefinite (-1); singular S^T Q or no progress: 0, and the
  // per-column KSP continues from the iterate.
  Side& sd = side[k];
  const Index nl = net->rows().size(), mm = m();
  const coevo::Mat& Bl = net->B_local();
  auto allreduce = [&](coevo::Mat& M) {
    coevo::Mat out(M.rows(), M.cols());
    MPI_Allreduce(M.data(), out.data(), static_cast<int>(M.size()), MPI_DOUBLE, MPI_SUM, comm());
    M = std::move(out);
  };
  MatHandle S, Q;
  check(MatCreateDense(comm(), static_cast<PetscInt>(nl), PETSC_DECIDE, static_cast<PetscInt>(n()),
                       static_cast<PetscInt>(mm), nullptr, S.out()),
        "MatCreateDense");
  bool have_q = false;
  auto product = [&](const coevo::Mat& X, PMat M, MatHandle& out, bool& have) -> coevo::Mat {
    PetscScalar* a = nullptr;
    PetscInt lda = 0;
    check(MatDenseGetLDA(S.get(), &lda), "MatDenseGetLDA");
    check(MatDenseGetArray(S.get(), &a), "MatDenseGetArray");
    for (Index j = 0; j < mm; ++j)
      Eigen::Map<coevo::Vec>(a + j * lda, nl) = X.col(j);
    check(MatDenseRestoreArray(S.get(), &a), "MatDenseRestoreArray");
    if (have) {
      ::Mat c = out.get();
      check(MatMatMult(M, S.get(), MAT_REUSE_MATRIX, PETSC_DEFAULT, &c), "MatMatMult");
    } else {
      check(MatMatMult(M, S.get(), MAT_INITIAL_MATRIX, PETSC_DEFAULT, out.out()), "MatMatMult");
    }
    have = true;
    const PetscScalar* q = nullptr;
    PetscInt ldq = 0;
    check(MatDenseGetLDA(out.get(), &ldq), "MatDenseGetLDA");
    check(MatDenseGetArrayRead(out.get(), &q), "MatDenseGetArrayRead");
    coevo::Mat Y(nl, mm);
    for (Index j = 0; j < mm; ++j) Y.col(j) = Eigen::Map<const coevo::Vec>(q + j * ldq, nl);
    check(MatDenseRestoreArrayRead(out.get(), &q), "MatDenseRestoreArrayRead");
    return Y;
  };
  coevo::Vec dinv = coevo::Vec::Ones(nl);
  if (s.pc == "jacobi") {
    VecHandle dg;
    check(MatCreateVecs(P.get(), dg.out(), nullptr), "MatCreateVecs");
    check(MatGetDiagonal(P.get(), dg.get()), "MatGetDiagonal");
    const PetscScalar* d = nullptr;
    check(VecGetArrayRead(dg.get(), &d), "VecGetArrayRead");
    int bad = 0, anybad = 0;
    for (Index i = 0; i < nl; ++i) {
      if (!(d[i] > 0)) bad = 1;
      else dinv(i) = 1.0 / d[i];
    }
    check(VecRestoreArrayRead(dg.get(), &d), "VecRestoreArrayRead");
    MPI_Allreduce(&bad, &anybad, 1, MPI_INT, MPI_MAX, comm());
    if (anybad) return -1;  // a diagonal entry <= 0: P is not positive definite
  }
  coevo::Mat X = (sd.y_local.rows() == nl && sd.y_local.cols() == mm) ? sd.y_local : coevo::Mat::Zero(nl, mm);
  coevo::Mat bn2 = Bl.colwise().squaredNorm();
  allreduce(bn2);
  coevo::Mat R = Bl - product(X, P.get(), Q, have_q);
  coevo::Mat Z, Sl, Ql, SQ;
  auto to_columns = [&] {  // the iterate into sd.y for the per-column KSP
    if (auto* o = out()) *o << "block CG: the block lost rank, per-column KSP from its iterate\n";
    for (Index j = 0; j < mm; ++j) {
      PetscScalar* a = nullptr;
      check(VecGetArray(sd.y[static_cast<std::size_t>(j)].get(), &a), "VecGetArray");
      Eigen::Map<coevo::Vec>(a, nl) = X.col(j);
      check(VecRestoreArray(sd.y[static_cast<std::size_t>(j)].get(), &a), "VecRestoreArray");
    }
  };
  const double tol2 = s.cg_tol * s.cg_tol;
  bool converged = false;
  for (int it = 0; it <= s.cg_max_iter; ++it) {
    Z = dinv.asDiagonal() * R;
    const Index kp = Sl.cols();  // the previous search block's width (0 at the start)
    coevo::Mat red(kp + 1, mm);   // [Q^T Z; column norms of R]
    if (kp > 0) red.topRows(kp) = Ql.transpose() * Z;
    red.row(kp) = R.colwise().squaredNorm();
    allreduce(red);
    converged = true;
    for (Index j = 0; j < mm; ++j)
      if (!(red(kp, j) <= tol2 * bn2(0, j))) converged = false;
    if (converged || it == s.cg_max_iter) break;
    // W = Z - S (S^T Q)^{-1} Q^T Z (P-conjugate to the previous block), then orth(W): the
    // eigenvectors of W^T W above 1e-12 of its largest eigenvalue (rank-revealing: dependent
    // columns of B, converged columns drop out; breakdown-free block CG)
    coevo::Mat W = Z;
    if (kp > 0) W -= Sl * SQ.llt().solve(red.topRows(kp));
    coevo::Mat G = W.transpose() * W;
    allreduce(G);
    Eigen::SelfAdjointEigenSolver<coevo::Mat> eg(0.5 * (G + G.transpose()));
    const double gmax = eg.eigenvalues()(mm - 1);
    Index keep = 0;
    for (Index j = 0; j < mm; ++j)
      if (eg.eigenvalues()(j) > 1e-12 * gmax) ++keep;
    if (!(gmax > 0) || keep == 0) {
      to_columns();
      return 0;
    }
    const coevo::Mat V = eg.eigenvectors().rightCols(keep) *
                         eg.eigenvalues().tail(keep).cwiseSqrt().cwiseInverse().asDiagonal();
    Sl = W * V;  // nl x keep, orthonormal columns
    coevo::Mat Spad = coevo::Mat::Zero(nl, mm);
    Spad.leftCols(keep) = Sl;
    Ql = product(Spad, P.get(), Q, have_q).leftCols(keep);
    coevo::Mat red2(keep, keep + mm);  // [S^T Q, S^T R]
    red2.leftCols(keep) = Sl.transpose() * Ql;
    red2.rightCols(mm) = Sl.transpose() * R;
    allreduce(red2);
    SQ = 0.5 * (red2.leftCols(keep) + red2.leftCols(keep).transpose());
    Eigen::SelfAdjointEigenSolver<coevo::Mat> es(SQ, Eigen::EigenvaluesOnly);
    const double top = es.eigenvalues().cwiseAbs().maxCoeff(), low = es.eigenvalues()(0);
    if (low < -1e3 * kU * top) return -1;  // negative curvature: P is indefinite
    if (!(low > 1e-13 * top)) {             // S^T P S singular to working precision
      to_columns();
      return 0;
    }
    const coevo::Mat alpha = SQ.llt().solve(red2.rightCols(mm));
    X += Sl * alpha;
    R -= Ql * alpha;
    e.iterations += static_cast<int>(keep);
  }
  if (!converged) {
    to_columns();
    return 0;  // the per-column KSP reports its own reason
  }
  // the true residual R = B - P Y and its allowance gamma_{k+3} (|B| + rho |Y| + |A| |Y|), one
  // product each (as the per-column path, column by column)
  const coevo::Mat Rt = Bl - product(X, P.get(), Q, have_q);
  MatHandle Q2;
  bool have_q2 = false;
  const coevo::Mat absX = X.cwiseAbs();
  const coevo::Mat ay = product(absX, net->abs_A(), Q2, have_q2) + std::abs(rho) * absX + Bl.cwiseAbs();
  coevo::Mat sums(1, 3);
  sums << Rt.squaredNorm(), ay.squaredNorm(), 0.0;
  coevo::Mat G = X.transpose() * X;
  allreduce(sums);
  allreduce(G);
  sd.gram = 0.5 * (G + G.transpose());
  sd.y_fro2 = sd.gram.trace();
  sd.res_fro = std::sqrt(sums(0, 0));
  sd.res_err = gamma_k(static_cast<double>(net->max_row_terms()) + 3.0) * std::sqrt(sums(0, 1));
  sd.valid = true;
  sd.y_local = std::move(X);
  return 1;
}

HEvaluation DistributedDesigner::Impl::h(double rho) {
  Timer t;
  HEvaluation e;
  e.rho = rho;
  if (!(rho > 0) || !std::isfinite(rho)) {
    e.h = e.h_lower = e.h_upper = kInf;
    e.seconds = t.seconds();
    return e;
  }
  // CG on an indefinite rho I -+ A need not meet negative curvature: below the Gershgorin
  // enclosure decide stability by the SLEPc estimate first (+inf when rho <= spectral radius).
  if (!(rho > std::max(std::abs(gersh_lo), std::abs(gersh_hi)))) {
    ensure_spectrum();
    if (!(rho > spec.spectral_radius)) {
      e.method = HMethod::TwoPoint;
      e.h = e.h_lower = e.h_upper = kInf;
      e.seconds = t.seconds();
      return e;
    }
  }
  {
    EventScope ev(events().h);
    two_point(rho, e);
  }
  e.seconds = t.seconds();
  explicit_rho = rho;
  explicit_h = e.h;
  if (auto* o = out())
    *o << "h(" << rho << ") = " << e.h << "  (" << e.iterations << " CG iterations, residual " << e.residual
       << ", " << e.seconds << " s)\n";
  if (s.callback && !s.callback(e)) interrupted = true;
  return e;
}

bool DistributedDesigner::Impl::prove_lambda_max_below(double s_try) {
  // Metzler A: s > lambda_max(A) iff s I - A is a nonsingular M-matrix iff some x > 0 has
  // (s I - A) x > 0. x from CG on (s I - A) x = 1; the test allows the rounding of the product.
  check(MatCopy(net->A(), P.get(), SAME_NONZERO_PATTERN), "MatCopy");
  check(MatScale(P.get(), -1.0), "MatScale");
  check(MatShift(P.get(), s_try), "MatShift");
  KspHandle k;
  check(KSPCreate(comm(), k.out()), "KSPCreate");
  check(KSPSetOperators(k.get(), P.get(), P.get()), "KSPSetOperators");
  check(KSPSetType(k.get(), KSPCG), "KSPSetType");
  PC pc;
  check(KSPGetPC(k.get(), &pc), "KSPGetPC");
  check(PCSetType(pc, PCJACOBI), "PCSetType");
  check(KSPSetTolerances(k.get(), 1e-8, 0.0, PETSC_DEFAULT, s.cg_max_iter), "KSPSetTolerances");
  VecHandle one, x, y, ax;
  check(VecDuplicate(b[0].get(), one.out()), "VecDuplicate");
  check(VecDuplicate(b[0].get(), x.out()), "VecDuplicate");
  check(VecDuplicate(b[0].get(), y.out()), "VecDuplicate");
  check(VecDuplicate(b[0].get(), ax.out()), "VecDuplicate");
  check(VecSet(one.get(), 1.0), "VecSet");
  check(KSPSolve(k.get(), one.get(), x.get()), "KSPSolve");
  KSPConvergedReason reason;
  check(KSPGetConvergedReason(k.get(), &reason), "KSPGetConvergedReason");
  last_rho = kNaN;  // P now holds another matrix
  if (reason < 0) return false;
  PetscReal xmin = 0;
  check(VecMin(x.get(), nullptr, &xmin), "VecMin");
  if (!(xmin > 0)) return false;
  check(MatMult(P.get(), x.get(), y.get()), "MatMult");
  // y - gamma (s |x| + |A| |x|) > 0 everywhere (x > 0, so |x| = x)
  check(MatMult(net->abs_A(), x.get(), ax.get()), "MatMult");
  check(VecAXPY(ax.get(), std::abs(s_try), x.get()), "VecAXPY");
  check(VecAXPY(y.get(), -gamma_k(static_cast<double>(net->max_row_terms()) + 3.0), ax.get()), "VecAXPY");
  PetscReal ymin = 0;
  check(VecMin(y.get(), nullptr, &ymin), "VecMin");
  return ymin > 0;
}

bool DistributedDesigner::Impl::frequency_certificate(double rho, ExactResult& r) {
  EventScope ev(events().certificate);
  if (!(last_rho == rho)) {
    HEvaluation e;
    two_point(rho, e);
    if (!e.stable) return false;
  }
  const Side sm = {{}, {}, side[0].gram, side[0].y_fro2, side[0].res_fro, side[0].res_err, side[0].valid};
  const Side sp = plus_dominated ? Side{}
                                 : Side{{}, {}, side[1].gram, side[1].y_fro2, side[1].res_fro, side[1].res_err, side[1].valid};
  // rigorous spectral enclosure: Gershgorin, tightened for a Metzler A by the M-matrix test
  double lmax_upper = gersh_hi, lmin_lower = gersh_lo;
  std::string how_max = "Gershgorin", how_min = "Gershgorin";
  if (gersh_hi >= rho) ensure_spectrum();
  if (gersh_hi >= rho && spec.metzler && spec.lambda_max < rho) {
    for (double f : {0.25, 0.5, 0.75, 0.9, 0.99}) {
      const double s_try = spec.lambda_max + f * (rho - spec.lambda_max);
      if (prove_lambda_max_below(s_try)) {
        lmax_upper = std::min(lmax_upper, s_try);
        how_max = "M-matrix test of s I - A (x > 0, (s I - A) x > 0)";
        break;
      }
    }
  }
  if (spec.nonnegative) {
    lmin_lower = std::max(lmin_lower, -lmax_upper);  // Perron-Frobenius
    how_min = "Perron-Frobenius (A >= 0)";
  }
  r.spectral_bound_method = "lambda_max: " + how_max + "; lambda_min: " + how_min;
  r.spectral_radius_upper = std::max(lmax_upper, -lmin_lower);
  if (!(rho > r.spectral_radius_upper)) return false;
  if (!sm.valid || (!plus_dominated && !sp.valid)) return false;
  const double P = static_cast<double>(size(comm()));
  auto block_norm_upper = [&](const Side& sd) {
    // |fl(G) - G| <= gamma_{n + P} |Y|^T |Y| (local sums, then a P-term reduction); eigenvalue
    // error <= c m u ||G|| (as the one-process bound)
    const double slack = gamma_k(static_cast<double>(n()) + P) * sd.y_fro2 + 10.0 * static_cast<double>(m()) * kU * sd.y_fro2;
    return std::sqrt(lambda_max_psd(sd.gram) + slack) * (1.0 + 4.0 * kU);
  };
  auto side_bound = [&](const Side& sd, double gap) {
    // true solution Y_hat + P^{-1} R, ||P^{-1}|| <= 1 / gap, ||R|| <= ||fl(R)|| + allowance
    const double rnorm = (sd.res_fro + sd.res_err) * (1.0 + 4.0 * kU);
    return block_norm_upper(sd) + rnorm / gap;
  };
  double worst = side_bound(sm, rho - lmax_upper);
  if (!plus_dominated) worst = std::max(worst, side_bound(sp, rho + lmin_lower));
  const double ub = std::sqrt(static_cast<double>(N)) * (1.0 + 4.0 * kU) * worst;
  r.h_upper = ub;
  if (plus_dominated) r.spectral_bound_method += "; z = -1 dominated (lambda_min(A) >= 0, Gershgorin)";
  // the root of theta_hat w^2 h_upper = (1 - margin) eta(w), as the one-process certificate:
  // omega*(h_upper / (1 - margin)) with the quotient rounded up
  const double scaled = ub / (1.0 - s.certificate_margin) * (1.0 + 4.0 * kU);
  const double wc = omega_star(scaled);
  r.omega_certified = wc;
  return wc > 0;
}

}  // namespace coevo::distributed
