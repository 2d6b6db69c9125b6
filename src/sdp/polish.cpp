// The orthogonal NT polish (detail/polish.hpp; docs/sdp.md, "control: the orthogonal NT polish
// (session 14)").
#include "coevo/sdp/detail/polish.hpp"
#include "coevo/sdp/detail/polish_data.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>
#include <vector>

#include "coevo/core/log.hpp"
#include "coevo/core/timer.hpp"
#include "coevo/sdp/certificate.hpp"
#include "coevo/sdp/detail/resolve.hpp"

namespace coevo::sdp::detail {

using namespace polish;  // NOLINT (the internals, detail/polish_data.hpp)


Index orthogonal_polish_rows(const Problem& p) {
  Index D = 0;
  for (const auto& b : p.blocks) D += svec_size(b);
  return D;
}

double orthogonal_polish_iteration_flops(const Problem& p) {
  const auto m = static_cast<double>(p.num_variables());
  const auto D = static_cast<double>(orthogonal_polish_rows(p));
  double f = 2.0 * m * m * D - 2.0 * m * m * m / 3.0 + 8.0 * m * D;  // QR, two solves (Q', Q each)
  for (const auto& b : p.blocks)
    if (b.kind == BlockKind::Dense) f += 40.0 * static_cast<double>(b.size) * static_cast<double>(b.size * b.size);
  // B's build: the dense product per F_i and block at most (the hub form is cheaper)
  for (std::size_t i = 1; i < p.F.size(); ++i) {
    std::vector<double> q(p.blocks.size(), 0.0);
    for (const Entry& e : p.F[i]) q[static_cast<std::size_t>(e.block)] += e.row == e.col ? 1.0 : 2.0;
    for (std::size_t k = 0; k < p.blocks.size(); ++k) {
      const auto nk = static_cast<double>(p.blocks[k].size);
      const double qk = std::min(nk, q[k]);
      if (p.blocks[k].kind == BlockKind::Dense && qk > 0) f += 2.0 * nk * qk * std::min(qk, nk) + 2.0 * nk * nk * qk;
    }
  }
  return f;
}

std::string orthogonal_polish_refusal(const Problem& p, const Settings& st, double double_iteration_work) {
  const Index m = p.num_variables();
  const double D = static_cast<double>(orthogonal_polish_rows(p));
  const double flops = orthogonal_polish_iteration_flops(p);
  if (m < 1) return "m = 0";
  if (D * static_cast<double>(m) > st.orthogonal_polish_max_entries)
    return "B' would have " + fmt("%.3g", D * static_cast<double>(m)) + " entries, above orthogonal_polish_max_entries = " +
           fmt("%g", st.orthogonal_polish_max_entries);
  if (static_cast<double>(m) > D)
    return "m = " + std::to_string(m) + " exceeds D = " + fmt("%.0f", D) + ": the constraints are dependent";
  if (double_iteration_work > 0.0 && flops > st.orthogonal_polish_cost * double_iteration_work)
    return "one iteration (" + fmt("%.3g", flops) + " flops) costs more than orthogonal_polish_cost = " +
           fmt("%g", st.orthogonal_polish_cost) + " double iterations (" + fmt("%.3g", double_iteration_work) + " each)";
  return {};
}

PolishOutcome orthogonal_polish(const Problem& p, const Vec& x0, const BlockMatrix& Y0, const Settings& st,
                                double double_iteration_work, int first_iteration, double elapsed_s,
                                double work_limit) {
  PolishOutcome out;
  Timer timer;
  const Index m = p.num_variables();
  const double D = static_cast<double>(orthogonal_polish_rows(p));
  const double flops = orthogonal_polish_iteration_flops(p);
  if (x0.size() != m || Y0.blocks.size() != p.blocks.size()) {
    out.why = "no pair to start from";
    return out;
  }
  out.why = orthogonal_polish_refusal(p, st, double_iteration_work);
  if (out.why.empty() && flops > work_limit)
    out.why = "one iteration (" + fmt("%.3g", flops) + " flops) is above its work cap of " + fmt("%.3g", work_limit) + " flops";
  if (!out.why.empty()) return out;
  const Data d = gather(p);
  Vec x = x0;
  BlockMatrix Y = Y0;
  BlockMatrix X = slack_of(d, x);
  Scaling sc;
  if (!nt_scaling(d, X, Y, sc)) {
    out.why = "X = sum x_i F_i - F_0 or Y of the start is not positive definite";
    return out;
  }
  out.started = true;
  auto merit_of = [&](const Vec& xx, const BlockMatrix& XX, const BlockMatrix& YY, Result& r) {
    r.x = xx;
    r.X = XX;
    r.Y = YY;
    return checked_tolerance_merit(p, r, st);
  };
  {
    Result r0;
    out.start_merit = merit_of(x, X, Y, r0);
  }
  if (st.verbose)
    coevo::log_stream(st.log) << "    (orthogonal NT polish: m = " << m << ", B' " << fmt("%.0f", D) << " x " << m
                              << ", " << fmt("%.3g", flops) << " flops per iteration; the start's checked merit "
                              << fmt("%.3g", out.start_merit) << " x the tolerances)\n";
  const auto ntot = static_cast<double>(d.n);
  const auto Dn = static_cast<Index>(D);
  double ref = out.start_merit;
  int last_progress = 0;
  Mat Bt(Dn, m);
  Vec rd(m), rt(Dn);
  out.why = "the iteration cap orthogonal_polish_max_iter = " + std::to_string(st.orthogonal_polish_max_iter) + " was reached";
  for (int it = 1; it <= st.orthogonal_polish_max_iter; ++it) {
    if (!(timer.seconds() + elapsed_s < st.time_limit_s)) {
      out.why = "the time limit was reached";
      break;
    }
    if (out.work + flops > work_limit) {
      out.why = "its work cap (" + fmt("%.3g", work_limit) + " flops) was reached";
      break;
    }
    // mu, the dual residual, B' and its QR.
    double xy = 0.0;
    for (std::size_t k = 0; k < d.blocks.size(); ++k) xy += X.blocks[k].cwiseProduct(Y.blocks[k]).sum();
    const double mu = xy / ntot;
    for (Index i = 0; i < m; ++i) rd(i) = p.c(i) - dot(d, static_cast<std::size_t>(i + 1), Y);
    for (Index i = 0; i < m; ++i) b_column(d, sc, static_cast<std::size_t>(i + 1), Bt.col(i));
    Eigen::HouseholderQR<Eigen::Ref<Mat>> qr(Bt);
    const auto R = qr.matrixQR().topLeftCorner(m, m).triangularView<Eigen::Upper>();
    const Vec diagR = qr.matrixQR().diagonal().head(m).cwiseAbs();
    if (!(diagR.minCoeff() > 0.0) || !diagR.allFinite()) {
      out.why = "B' is rank deficient (a zero on R's diagonal)";
      break;
    }
    const Vec y = R.transpose().solve(rd);
    // (dx, v) of v + B' dx = rt, B v = rd (the least-squares form of the NT Newton system)
    auto solve = [&](const Vec& r, Vec& dx, Vec& v) {
      Vec w = qr.householderQ().adjoint() * r;
      dx = R.solve(Vec(w.head(m) - y));
      w.head(m) = y;
      v = qr.householderQ() * w;
    };
    // Predictor: rt = -lambda (sigma = 0).
    rt.setZero();
    for (std::size_t k = 0; k < d.blocks.size(); ++k) {
      const Vec& lam = sc.lam[k];
      for (Index j = 0; j < lam.size(); ++j)
        rt(d.offset[k] + (d.blocks[k].kind == BlockKind::Dense ? j * (j + 1) / 2 + j : j)) = -lam(j);
    }
    Vec dxa, va;
    solve(rt, dxa, va);
    const Vec dXa = rt - va;  // scaled primal direction B' dx
    const double ap_a = std::min(1.0, max_step(d, sc, dXa)), ad_a = std::min(1.0, max_step(d, sc, va));
    double xy_a = 0.0;  // <lambda + ap dXa, lambda + ad dYa> (the scaled pair has <X, Y>)
    for (std::size_t k = 0; k < d.blocks.size(); ++k) {
      const Vec& lam = sc.lam[k];
      const Index o = d.offset[k];
      if (d.blocks[k].kind == BlockKind::Dense) {
        Mat A = ap_a * smat(dXa, o, lam.size()), B = ad_a * smat(va, o, lam.size());
        A.diagonal() += lam;
        B.diagonal() += lam;
        xy_a += A.cwiseProduct(B).sum();
      } else {
        xy_a += ((lam + ap_a * dXa.segment(o, lam.size())).array() * (lam + ad_a * va.segment(o, lam.size())).array()).sum();
      }
    }
    const double sigma = std::clamp(std::pow(std::max(xy_a, 0.0) / std::max(xy, 1e-300), 3.0), 0.0, 1.0);
    // Corrector: lambda o (dX~ + dY~) = sigma mu I - lambda^2 - dXa o dYa (o: the Jordan product).
    for (std::size_t k = 0; k < d.blocks.size(); ++k) {
      const Vec& lam = sc.lam[k];
      const Index o = d.offset[k];
      const Index nk = lam.size();
      if (d.blocks[k].kind == BlockKind::Dense) {
        const Mat A = smat(dXa, o, nk), B = smat(va, o, nk);
        Mat H = -0.5 * (A * B + B * A);
        H.diagonal().array() += sigma * mu - lam.array().square();
        for (Index c = 0; c < nk; ++c) {
          const Index base = o + c * (c + 1) / 2;
          for (Index r = 0; r < c; ++r) rt(base + r) = kSqrt2 * 2.0 * H(r, c) / (lam(r) + lam(c));
          rt(base + c) = H(c, c) / lam(c);
        }
      } else {
        for (Index j = 0; j < nk; ++j)
          rt(o + j) = (sigma * mu - lam(j) * lam(j) - dXa(o + j) * va(o + j)) / lam(j);
      }
    }
    Vec dx, v;
    solve(rt, dx, v);
    const Vec dXs = rt - v;
    double ap = std::min(1.0, st.step_to_boundary * max_step(d, sc, dXs));
    double ad = std::min(1.0, st.step_to_boundary * max_step(d, sc, v));
    const BlockMatrix dY = unscale_dual(d, sc, v);
    // The new pair, each side shortened while its Cholesky fails (rounding at the boundary).
    Vec xn;
    BlockMatrix Xn, Yn;
    bool ok = false, okd = false;
    for (int tries = 0; tries < 20; ++tries) {
      xn = x + ap * dx;
      Xn = slack_of(d, xn);
      if ((ok = positive_definite(d, Xn))) break;
      ap *= 0.8;
    }
    for (int tries = 0; ok && tries < 20; ++tries) {
      Yn = Y;
      for (std::size_t k = 0; k < d.blocks.size(); ++k) Yn.blocks[k] += ad * dY.blocks[k];
      if ((okd = positive_definite(d, Yn))) break;
      ad *= 0.8;
    }
    if (!ok || !okd) {
      out.why = "no step keeps X and Y positive definite";
      break;
    }
    x = std::move(xn);
    X = std::move(Xn);
    Y = std::move(Yn);
    out.iterations = it;
    out.work += flops;
    Result r;
    SolutionCheck chk;
    r.x = x;
    r.X = X;
    r.Y = Y;
    const double merit = checked_tolerance_merit(p, r, st, &chk);
    IterationInfo ii;
    ii.iteration = first_iteration + it;
    info_from_check(chk, ii);  // (the checked numbers, resolve.hpp's convention)
    ii.mu = mu;
    ii.step_primal = ap;
    ii.step_dual = ad;
    ii.sigma = sigma;
    ii.time_s = elapsed_s + timer.seconds();
    if (st.verbose) {
      char line[200];
      std::snprintf(line, sizeof line, "%3d %+.7e %+.7e %9.2e %9.2e %9.2e %9.2e %8.2e %8.2e %7.2e  (polish, checked merit %.3g)\n",
                    ii.iteration, ii.primal_objective, ii.dual_objective, ii.rel_gap, ii.primal_infeasibility,
                    ii.dual_infeasibility, mu, ap, ad, sigma, merit);
      coevo::log_stream(st.log) << line;
    }
    if (merit < out.best_merit) {
      out.best_merit = merit;
      out.best = r;
      class_by_check(p, out.best, st);
      out.best.info.iterations = it;
      out.best.info.mu = mu;
    }
    if (st.callback && !st.callback(ii)) {
      out.interrupted = true;
      out.why = "stopped by the callback at iteration " + std::to_string(ii.iteration);
      break;
    }
    if (merit <= 1.0) {
      out.accepted = true;
      out.result = std::move(r);
      out.result.status = Status::Solved;
      out.result.info = out.best.info;
      out.why = "iteration " + std::to_string(it) + ": checked relative gap " + fmt("%.1e", chk.rel_gap) +
                ", dual equations " + fmt("%.1e", chk.dual_equation_residual) + ", cone violations " +
                fmt("%.1e", chk.primal_cone_violation) + " / " + fmt("%.1e", chk.dual_cone_violation);
      break;
    }
    if (merit < 0.9 * ref) {
      ref = merit;
      last_progress = it;
    } else if (it - last_progress >= 3) {
      out.why = "no progress: the checked merit did not fall by 10 % within 3 iterations (best " +
                fmt("%.3g", out.best_merit) + " x the tolerances)";
      break;
    }
    if (!nt_scaling(d, X, Y, sc)) {
      out.why = "the NT scaling of iteration " + std::to_string(it) + " failed";
      break;
    }
  }
  return out;
}

DirectionErrors nt_direction_dual_errors(const Problem& p, const Vec& x, const BlockMatrix& Y, double sigma) {
  const Data d = gather(p);
  const Index m = p.num_variables();
  const BlockMatrix X = slack_of(d, x);
  Scaling sc;
  if (!nt_scaling(d, X, Y, sc)) throw invalid_input("nt_direction_dual_errors: X or Y is not positive definite");
  double xy = 0.0;
  for (std::size_t k = 0; k < d.blocks.size(); ++k) xy += X.blocks[k].cwiseProduct(Y.blocks[k]).sum();
  const double mu = xy / static_cast<double>(d.n);
  Vec rd(m);
  for (Index i = 0; i < m; ++i) rd(i) = p.c(i) - dot(d, static_cast<std::size_t>(i + 1), Y);
  Mat Bt(d.D, m);
  for (Index i = 0; i < m; ++i) b_column(d, sc, static_cast<std::size_t>(i + 1), Bt.col(i));
  Vec rt = Vec::Zero(d.D);  // svec(sigma mu lambda^{-1} - lambda)
  for (std::size_t k = 0; k < d.blocks.size(); ++k)
    for (Index j = 0; j < sc.lam[k].size(); ++j)
      rt(d.offset[k] + (d.blocks[k].kind == BlockKind::Dense ? j * (j + 1) / 2 + j : j)) =
          sigma * mu / sc.lam[k](j) - sc.lam[k](j);
  auto dual_error = [&](const Vec& v) {
    const BlockMatrix dY = unscale_dual(d, sc, v);
    double e = 0.0;
    for (Index i = 0; i < m; ++i) e = std::max(e, std::abs(dot(d, static_cast<std::size_t>(i + 1), dY) - rd(i)));
    return e;
  };
  DirectionErrors out;
  out.rd = rd.cwiseAbs().maxCoeff();
  {  // normal equations: M dx = B rt - rd, v = rt - B' dx
    const Mat M = Bt.transpose() * Bt;
    const double base = 1e-14 * (1.0 + M.diagonal().maxCoeff());
    Eigen::LLT<Mat> llt(M);
    for (double shift = base; llt.info() != Eigen::Success && shift < 1e-2 * (1.0 + M.diagonal().maxCoeff()); shift *= 10.0) {
      llt.compute(M + shift * Mat::Identity(m, m));
      out.shift = shift;
    }
    const Vec dx = llt.solve(Vec(Bt.transpose() * rt - rd));
    out.normal_equations = dual_error(rt - Bt * dx);
  }
  Eigen::HouseholderQR<Eigen::Ref<Mat>> qr(Bt);
  const auto R = qr.matrixQR().topLeftCorner(m, m).triangularView<Eigen::Upper>();
  const Vec y = R.transpose().solve(rd);
  Vec w = qr.householderQ().adjoint() * rt;
  w.head(m) = y;
  out.qr = dual_error(qr.householderQ() * w);
  return out;
}

}  // namespace coevo::sdp::detail
