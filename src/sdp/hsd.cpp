// The homogeneous self-dual embedding of detail/hsd.hpp (issue 17 item 3, docs/sdp.md "Ill-posed
// hinf"), instantiated for double, long double and binary128.
//
// detail/hsd.hpp must stay the first include: the binary128 std:: overloads of scalar_traits.hpp
// have to precede <Eigen/Core>.
#include "coevo/sdp/detail/hsd.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <utility>
#include <vector>

#include "coevo/core/log.hpp"
#include "coevo/core/timer.hpp"
#include "coevo/sdp/certificate.hpp"
#include "coevo/sdp/detail/ipm.hpp"
#include "coevo/sdp/detail/resolve.hpp"

namespace coevo::sdp::detail {

namespace {

template <class S>
using MatS = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
template <class S>
using VecS = Eigen::Matrix<S, Eigen::Dynamic, 1>;
template <class S>
using Blocks = std::vector<MatS<S>>;  // one dense matrix per block (diagonal blocks too)

template <class S>
S dot(const Blocks<S>& A, const Blocks<S>& B) {
  S s = 0;
  for (std::size_t k = 0; k < A.size(); ++k) s += A[k].cwiseProduct(B[k]).sum();
  return s;
}

template <class S>
MatS<S> sym(const MatS<S>& A) {
  return (A + A.transpose()) / S(2);
}

// The data in S: F_0 and c, every block of F_0 dense; A*(x), A(Y) and the Schur matrix come from
// the sparse operators and kernels of detail::Ipm<S> (ipm.hpp), built once on the same problem.
template <class S>
struct Data {
  Index m = 0, n = 0;
  std::vector<Index> sizes;
  std::vector<bool> diagonal;  // an LP block (held dense here, diagonal in the Ipm's layout)
  Blocks<S> F0;
  VecS<S> c;
  Ipm<S> w;  // operators and Schur kernels (its iterates are only the inputs of schur())
  explicit Data(const Problem& p) : m(p.num_variables()) {
    for (const auto& b : p.blocks) {
      sizes.push_back(b.size);
      diagonal.push_back(b.kind == BlockKind::Diagonal);
      n += b.size;
    }
    for (Index s : sizes) F0.push_back(MatS<S>::Zero(s, s));
    for (const Entry& e : p.F[0]) {
      auto& B = F0[static_cast<std::size_t>(e.block)];
      B(e.row, e.col) += S(e.value);
      if (e.row != e.col) B(e.col, e.row) += S(e.value);
    }
    c = p.c.template cast<S>();
    w.build(p);
  }
  // Counted work of one embedding iteration (double-flop equivalents): the Ipm's model of its
  // Schur matrix and dense blocks, plus the LP blocks the embedding holds dense (~20 n^3 per block
  // for its products, factors and step lengths; the Ipm counts them as diagonal).
  [[nodiscard]] double iteration_work() const {
    double f = 0.0;
    for (std::size_t k = 0; k < sizes.size(); ++k)
      if (diagonal[k]) f += 20.0 * std::pow(static_cast<double>(sizes[k]), 3);
    return w.iteration_work() + ScalarTraits<S>::flop_cost * f;
  }
  // dense blocks -> the Ipm's layout (an LP block as its diagonal column)
  void to_ipm(const Blocks<S>& B, typename Ipm<S>::BlockMatrix& out) const {
    for (std::size_t k = 0; k < sizes.size(); ++k) {
      if (diagonal[k]) out.blocks[k] = B[k].diagonal();
      else out.blocks[k] = B[k];
    }
  }
  Blocks<S> lin(const VecS<S>& x) {  // A*(x) = sum x_i F_i
    w.apply_A(x, w.tmp);
    Blocks<S> R(sizes.size());
    for (std::size_t k = 0; k < sizes.size(); ++k) {
      if (diagonal[k]) R[k] = w.tmp.blocks[k].col(0).asDiagonal();
      else R[k] = w.tmp.blocks[k];
    }
    return R;
  }
  VecS<S> adj(const Blocks<S>& Y) {  // A(Y)_i = <F_i, Y>
    to_ipm(Y, w.tmp);
    VecS<S> r(m);
    w.adjoint(w.tmp, r);
    return r;
  }
  // The HKM Schur matrix M_ij = <F_i, X^-1 F_j Y> (= <F_i, Y F_j X^-1>), from the Ipm's kernels
  // (the cheapest per constraint: low-rank, sparse or dense).
  MatS<S> schur(const Blocks<S>& Xi, const Blocks<S>& Y) {
    to_ipm(Xi, w.Xinv);
    to_ipm(Y, w.Y);
    w.schur();  // (lower triangle)
    return w.M.template selfadjointView<Eigen::Lower>();
  }
};

// Largest alpha with V + alpha dV ⪰ 0 (from the eigenvalues, in double, of L^-1 dV L^-T).
template <class S>
double max_step(const std::vector<Eigen::LLT<MatS<S>>>& llt, const Blocks<S>& dV) {
  double alpha = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < dV.size(); ++k) {
    MatS<S> W = dV[k];
    llt[k].matrixL().solveInPlace(W);
    W.transposeInPlace();
    llt[k].matrixL().solveInPlace(W);
    const Eigen::MatrixXd Wd = sym<S>(W).template cast<double>();
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Wd, Eigen::EigenvaluesOnly);
    const double lmin = es.eigenvalues()(0);
    if (lmin < 0.0) alpha = std::min(alpha, -1.0 / lmin);
  }
  return alpha;
}

// The iterate of the embedding in arithmetic S.
template <class S>
struct State {
  VecS<S> x;
  Blocks<S> X, Y;
  S tau = 1, kappa = 1;
};

template <class T, class S>
State<T> widen(const State<S>& z) {
  State<T> w;
  w.x = z.x.template cast<T>();
  for (const auto& B : z.X) w.X.push_back(B.template cast<T>());
  for (const auto& B : z.Y) w.Y.push_back(B.template cast<T>());
  w.tau = T(z.tau);
  w.kappa = T(z.kappa);
  return w;
}

// The bookkeeping of one hsd_in call, shared by its stages.
struct Run {
  Run(const Problem& p_, const Settings& st_, HsdOutcome& out_, int first, double elapsed, double limit)
      : p(p_), st(st_), out(out_), first_iteration(first), elapsed_s(elapsed), work_limit(limit) {}
  const Problem& p;
  const Settings& st;
  HsdOutcome& out;
  int first_iteration;
  double elapsed_s;
  double work_limit;
  Timer timer;
  int it = 0;                     // embedding iteration, over all stages
  double best = std::numeric_limits<double>::infinity();
  int best_at = 0;                // the last iteration whose pair was 10% better than the best before
  std::vector<double> best_hist;  // best merit after the check of iteration i
  std::string stages;             // "double 18, long double 9, binary128 25"
  int stage_start = 0;
  int collapse = 0;               // iterations in a row whose merit exceeded kHsdCollapseFactor x the best
};

enum class StageEnd { Next, Done };

// One stage of the embedding in arithmetic S, from z. Every iteration checks its rounded pair first
// (unless checked_first: the previous stage checked this iterate). Before the last stage it returns
// Next, z the current iterate, when S no longer resolves the Newton direction (its relative
// residual above kHsdStageSwitchError) or fails (a lost factorisation, no step, no progress);
// Done when the run stopped (out filled).
template <class S>
StageEnd run_stage(Run& r, Data<S>& d, State<S>& z, bool last, bool checked_first) {
  const Problem& p = r.p;
  const Settings& st = r.st;
  HsdOutcome& out = r.out;
  const std::size_t nb = d.sizes.size();
  const Index m = d.m;
  VecS<S>& x = z.x;
  Blocks<S>& X = z.X;
  Blocks<S>& Y = z.Y;
  S& tau = z.tau;
  S& kappa = z.kappa;
  const S nn = S(static_cast<double>(d.n + 1));
  const Blocks<S>& F0 = d.F0;
  auto end_stage = [&](StageEnd e) {
    if (!r.stages.empty()) r.stages += ", ";
    r.stages += std::string(ScalarTraits<S>::name) + " " + std::to_string(r.it - r.stage_start);
    r.stage_start = r.it;
    if (e == StageEnd::Next) r.best_at = r.it;  // (the next stage gets its own 15 iterations)
    return e;
  };
  for (bool check = !checked_first;; ++r.it, check = true) {
    const int it = r.it;
    out.iterations = it;
    out.last_tau = static_cast<double>(tau);
    out.last_kappa = static_cast<double>(kappa);
    const S mu = (dot(X, Y) + tau * kappa) / nn;
    if (check) {
      // (x, Y) / tau rounded to double and checked independently (certificate.hpp)
      const Vec xd = (x / tau).template cast<double>();
      BlockMatrix Yd = BlockMatrix::zeros(p.blocks);
      for (std::size_t k = 0; k < nb; ++k) {
        const MatS<S> Yk = Y[k] / tau;
        if (p.blocks[k].kind == BlockKind::Dense) Yd.blocks[k] = Yk.template cast<double>();
        else Yd.blocks[k] = Yk.diagonal().template cast<double>();
      }
      const SolutionCheck chk = check_solution(p, xd, Yd);
      // (X recomputed from x: checked_primal_error is the primal cone violation)
      const double merit = tolerance_merit(chk, st.eps_feas, st.eps_gap);  // (+inf on a NaN term)
      IterationInfo ii;
      ii.iteration = r.first_iteration + it;
      info_from_check(chk, ii);
      ii.mu = static_cast<double>(mu);
      ii.time_s = r.elapsed_s + r.timer.seconds();
      if (st.verbose) {
        char line[200];
        std::snprintf(line, sizeof line, "%3d %+.7e %+.7e %9.2e %9.2e %9.2e %9.2e tau %8.2e kappa %8.2e\n",
                      ii.iteration, ii.primal_objective, ii.dual_objective, ii.rel_gap, ii.primal_infeasibility,
                      ii.dual_infeasibility, ii.mu, out.last_tau, static_cast<double>(kappa));
        coevo::log_stream(st.log) << line;
      }
      if (st.callback && !st.callback(ii)) {
        out.interrupted = true;
        out.why = "stopped by the callback at iteration " + std::to_string(ii.iteration);
        return end_stage(StageEnd::Done);
      }
      // the rounded pair as a Result with the checked numbers
      auto as_result = [&](Status s) {
        Result res;
        res.status = s;
        res.x = xd;
        res.X = primal_slack(p, xd);
        res.Y = Yd;
        res.info.iterations = it;
        info_from_check(chk, res.info);
        res.info.mu = ii.mu;
        return res;
      };
      // (a collapse: the pair's merit above kHsdCollapseFactor x the best for kHsdCollapseIterations
      // iterations in a row)
      r.collapse = merit > kHsdCollapseFactor * r.best ? r.collapse + 1 : 0;
      if (std::isfinite(merit) && merit < r.best) {
        if (merit < 0.9 * r.best) r.best_at = it;
        r.best = merit;
        out.best_merit = merit;
        out.best = as_result(merit <= st.reduced_factor ? Status::AlmostSolved : Status::NumericalError);
        out.best_iteration = it;
        out.best_tau = out.last_tau;
      }
      r.best_hist.push_back(r.best);
      if (merit <= 1.0) {  // (cone violations, dual equations and gap within the tolerances)
        out.result = as_result(Status::Solved);
        out.accepted = true;
        out.why = "tolerances met by the rounded pair (x, Y) / tau of embedding iteration " + std::to_string(it) +
                  " (tau = " + fmt("%.2e", out.last_tau) + ")";
        return end_stage(StageEnd::Done);
      }
      if (it >= st.max_iter) {
        out.why = "iteration limit " + std::to_string(st.max_iter) + " reached";
        return end_stage(StageEnd::Done);
      }
    }
    if (r.collapse >= kHsdCollapseIterations) {
      r.collapse = 0;
      if (!last) return end_stage(StageEnd::Next);
      out.why = "its rounded pairs left the best one (" + std::to_string(kHsdCollapseIterations) +
                " iterations above " + fmt("%g", kHsdCollapseFactor) + " x its " + fmt("%.2g", r.best) +
                " x the tolerances, tau = " + fmt("%.2e", out.last_tau) + ")";
      return end_stage(StageEnd::Done);
    }
    if (it - r.best_at >= 15) {
      if (!last) return end_stage(StageEnd::Next);
      out.why = "no 10% progress of the checked rounded pair in 15 iterations (best " + fmt("%.2g", r.best) +
                " x the tolerances, tau = " + fmt("%.2e", out.last_tau) + ")";
      return end_stage(StageEnd::Done);
    }
    if (r.elapsed_s + r.timer.seconds() >= st.time_limit_s) {
      out.why = "time limit reached";
      return end_stage(StageEnd::Done);
    }
    // The cost cap: beyond work_limit only while the best checked pair improves by
    // kHsdProgressFactor over kHsdProgressWindow iterations, and never beyond kHsdHardCap x it.
    const double next = d.iteration_work();
    if (out.work + next > r.work_limit) {
      const auto h = r.best_hist.size();
      const bool progressing = h > static_cast<std::size_t>(kHsdProgressWindow) &&
                               r.best_hist[h - 1] * kHsdProgressFactor <= r.best_hist[h - 1 - kHsdProgressWindow];
      if (!progressing || out.work + next > kHsdHardCap * r.work_limit) {
        out.work_capped = true;
        const std::string reason =
            progressing ? "the hard cap " + fmt("%g", kHsdHardCap) + " x" : std::string("no longer progressing");
        out.why = "its cost cap of " + fmt("%.3g", r.work_limit) + " flops was reached (" + reason + "; best " +
                  fmt("%.2g", r.best) + " x the tolerances)";
        return end_stage(StageEnd::Done);
      }
      out.beyond_cap = true;
    }
    out.work += next;
    // Factorisations and the Schur matrix M_ij = <F_i, X^-1 F_j Y>.
    std::vector<Eigen::LLT<MatS<S>>> lx(nb), ly(nb);
    Blocks<S> Xi(nb);
    auto fail = [&](const std::string& why) {
      if (!last) return end_stage(StageEnd::Next);  // (the next stage, wider, from this iterate)
      out.why = why;
      return end_stage(StageEnd::Done);
    };
    for (std::size_t k = 0; k < nb; ++k) {
      lx[k].compute(X[k]);
      ly[k].compute(Y[k]);
      if (lx[k].info() != Eigen::Success || ly[k].info() != Eigen::Success)
        return fail("an iterate lost positive definiteness at embedding iteration " + std::to_string(it));
      Xi[k] = MatS<S>::Identity(d.sizes[k], d.sizes[k]);
      lx[k].solveInPlace(Xi[k]);
      Xi[k] = sym<S>(Xi[k]);
    }
    Blocks<S> Rp = d.lin(x);
    for (std::size_t k = 0; k < nb; ++k) Rp[k] -= tau * F0[k] + X[k];
    const VecS<S> Rd = d.adj(Y) - tau * d.c;
    const S Rg = dot(F0, Y) - d.c.dot(x) - kappa;
    // M, and a_i = <F_i, X^-1 F_0 Y>, s0 = <F_0, X^-1 F_0 Y>
    const MatS<S> M = d.schur(Xi, Y);
    Blocks<S> G0(nb);
    for (std::size_t k = 0; k < nb; ++k) G0[k] = Xi[k] * F0[k] * Y[k];
    const VecS<S> a = d.adj(G0);
    const S s0 = dot(F0, G0);
    Eigen::LLT<MatS<S>> lm(M);
    if (lm.info() != Eigen::Success) {
      S shift = S(1e-30) * (S(1) + M.diagonal().maxCoeff());
      for (int t = 0; t < 20 && lm.info() != Eigen::Success; ++t, shift *= S(100))
        lm.compute(M + shift * MatS<S>::Identity(m, m));
      if (lm.info() != Eigen::Success)
        return fail("the Schur matrix could not be factored at embedding iteration " + std::to_string(it));
    }
    const VecS<S> q = lm.solve(a - d.c);
    struct Dir {
      VecS<S> dx;
      Blocks<S> dX, dY;
      S dtau = 0, dkappa = 0;
    };
    // The Newton direction for targets sigma mu (XY and tau kappa) and residuals times (1 - eta);
    // corr: Mehrotra's second-order terms (sym(X^-1 dXa dYa), dtau_a dkappa_a), empty for none.
    auto direction = [&](S sigma, S eta, const Blocks<S>* corrX, S corr_tk) {
      Blocks<S> T(nb), XRY(nb);
      for (std::size_t k = 0; k < nb; ++k) {
        T[k] = sigma * mu * Xi[k] - Y[k];
        if (corrX) T[k] -= (*corrX)[k];
        XRY[k] = sym<S>(Xi[k] * Rp[k] * Y[k]);
      }
      const VecS<S> pv = lm.solve(d.adj(T) - eta * d.adj(XRY) + eta * Rd);
      const S b0 = dot(F0, T), t0 = dot(F0, XRY);
      const S kt = sigma * mu - tau * kappa - corr_tk;
      const S num = -eta * Rg - b0 + a.dot(pv) + eta * t0 + d.c.dot(pv) + kt / tau;
      const S den = -a.dot(q) + s0 - d.c.dot(q) + kappa / tau;
      Dir dr;
      dr.dtau = num / den;
      dr.dx = pv + dr.dtau * q;
      dr.dX = d.lin(dr.dx);
      dr.dY.resize(nb);
      for (std::size_t k = 0; k < nb; ++k) {
        dr.dX[k] += eta * Rp[k] - dr.dtau * F0[k];
        dr.dX[k] = sym<S>(dr.dX[k]);
        dr.dY[k] = T[k] - sym<S>(Xi[k] * dr.dX[k] * Y[k]);
      }
      dr.dkappa = (kt - kappa * dr.dtau) / tau;
      return dr;
    };
    auto step_length = [&](const Dir& dr) {
      double al = std::min(max_step<S>(lx, dr.dX), max_step<S>(ly, dr.dY));
      if (dr.dtau < 0) al = std::min(al, static_cast<double>(-tau / dr.dtau));
      if (dr.dkappa < 0) al = std::min(al, static_cast<double>(-kappa / dr.dkappa));
      return al;
    };
    const Dir pred = direction(S(0), S(1), nullptr, S(0));
    const S ap = S(std::min(1.0, step_length(pred)));
    Blocks<S> Xa(nb), Ya(nb);
    for (std::size_t k = 0; k < nb; ++k) {
      Xa[k] = X[k] + ap * pred.dX[k];
      Ya[k] = Y[k] + ap * pred.dY[k];
    }
    const S mua = (dot(Xa, Ya) + (tau + ap * pred.dtau) * (kappa + ap * pred.dkappa)) / nn;
    S sigma = mua / mu;
    sigma = std::min(S(1), sigma * sigma * sigma);
    Blocks<S> corr(nb);
    for (std::size_t k = 0; k < nb; ++k) corr[k] = sym<S>(Xi[k] * pred.dX[k] * pred.dY[k]);
    const Dir dir = direction(sigma, S(1) - sigma, &corr, pred.dtau * pred.dkappa);
    // Before the last stage: the relative residual of the direction in the linearised dual
    // equations, |A(dY) - dtau c + eta Rd| / (|A(dY)| + |dtau c| + |eta Rd|); where it exceeds
    // kStageSwitchError the arithmetic S no longer resolves the step: hand the iterate on.
    if (!last) {
      const VecS<S> ady = d.adj(dir.dY);
      const VecS<S> eRd = (S(1) - sigma) * Rd;
      const S e = (ady - dir.dtau * d.c + eRd).norm() / (ady.norm() + std::abs(dir.dtau) * d.c.norm() + eRd.norm());
      if (!(static_cast<double>(e) <= kHsdStageSwitchError)) return end_stage(StageEnd::Next);
    }
    S al = S(std::min(1.0, st.step_to_boundary * step_length(dir)));
    // take the step; shorten it if rounding made an iterate indefinite
    for (int t = 0;; ++t) {
      bool ok = tau + al * dir.dtau > 0 && kappa + al * dir.dkappa > 0;
      Blocks<S> Xn(nb), Yn(nb);
      for (std::size_t k = 0; k < nb && ok; ++k) {
        Xn[k] = sym<S>(X[k] + al * dir.dX[k]);
        Yn[k] = sym<S>(Y[k] + al * dir.dY[k]);
        ok = Eigen::LLT<MatS<S>>(Xn[k]).info() == Eigen::Success && Eigen::LLT<MatS<S>>(Yn[k]).info() == Eigen::Success;
      }
      if (ok) {
        x += al * dir.dx;
        X = std::move(Xn);
        Y = std::move(Yn);
        tau += al * dir.dtau;
        kappa += al * dir.dkappa;
        break;
      }
      if (t == 5)
        return fail("no step keeps the iterate positive definite at embedding iteration " + std::to_string(it));
      al /= S(2);
    }
  }
}

// The stages and the cap into out.why.
void finish(Run& r) {
  r.out.stages = r.stages;
  r.out.why += " (iterations: " + r.stages;
  if (r.out.beyond_cap)
    r.out.why +=
        "; continued past its cost cap of " + fmt("%.3g", r.work_limit) + " flops while its best pair improved";
  r.out.why += ")";
}

}  // namespace

template <class S>
HsdOutcome hsd_in(const Problem& p, const Settings& st, int first_iteration, double elapsed_s, double work_limit,
                  bool staged) {
  p.validate();
  HsdOutcome out;
  Run r(p, st, out, first_iteration, elapsed_s, work_limit);
  State<S> z;
  bool checked = false;
  // (the staged start: double, then long double, each while it resolves the direction, then S)
  if (staged && ScalarTraits<S>::digits > ScalarTraits<double>::digits) {
    Data<double> dd(p);
    State<double> zd;
    zd.x = Vec::Zero(dd.m);
    for (Index s : dd.sizes) {
      zd.X.push_back(Eigen::MatrixXd::Identity(s, s));
      zd.Y.push_back(Eigen::MatrixXd::Identity(s, s));
    }
    if (run_stage<double>(r, dd, zd, false, false) == StageEnd::Done) {
      finish(r);
      return out;
    }
    checked = true;
    if constexpr (ScalarTraits<S>::digits > ScalarTraits<long double>::digits) {
      Data<long double> dl(p);
      State<long double> zl = widen<long double>(zd);
      if (st.verbose) coevo::log_stream(st.log) << "    (embedding: continuing in long double)\n";
      if (run_stage<long double>(r, dl, zl, false, true) == StageEnd::Done) {
        finish(r);
        return out;
      }
      z = widen<S>(zl);
    } else {
      z = widen<S>(zd);
    }
    if (st.verbose) coevo::log_stream(st.log) << "    (embedding: continuing in " << ScalarTraits<S>::name << ")\n";
  } else {
    z.x = VecS<S>::Zero(p.num_variables());
    for (const auto& b : p.blocks) {
      z.X.push_back(MatS<S>::Identity(b.size, b.size));
      z.Y.push_back(MatS<S>::Identity(b.size, b.size));
    }
  }
  Data<S> d(p);
  run_stage<S>(r, d, z, true, checked);
  finish(r);
  return out;
}

template <class S>
double hsd_iteration_work(const Problem& p) {
  return Data<S>(p).iteration_work();
}

template HsdOutcome hsd_in<double>(const Problem&, const Settings&, int, double, double, bool);
template HsdOutcome hsd_in<long double>(const Problem&, const Settings&, int, double, double, bool);
#if defined(__SIZEOF_FLOAT128__)
template HsdOutcome hsd_in<binary128>(const Problem&, const Settings&, int, double, double, bool);
template double hsd_iteration_work<binary128>(const Problem&);
#endif

}  // namespace coevo::sdp::detail
