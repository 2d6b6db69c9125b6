// Facial reduction, step 4: the solver's driver (include/coevo/sdp/facial_reduction.hpp,
// docs/sdp.md "Facial reduction inside the solver"): rounds of search, verification and reduction,
// the reduced problem solved, its answer lifted and accepted only when the acceptance rule passes
// on the original data (the trace bound, the mass off the face, the face's angle and the value it
// can miss).
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "coevo/core/log.hpp"
#include "coevo/core/timer.hpp"
#include "coevo/sdp/certificate.hpp"
#include "coevo/sdp/detail/facial_reduction.hpp"
#include "coevo/sdp/detail/facial_reduction_sparse.hpp"
#include "coevo/sdp/facial_reduction.hpp"
#include "coevo/sdp/solver.hpp"

namespace coevo::sdp {

using detail::fmt;

namespace {

// The face so far: per original block the composed basis, per current block its original block,
// per current constraint its original index.
struct Face {
  std::vector<Mat> V;
  std::vector<std::size_t> orig_block;
  std::vector<Index> orig_constraint;
  double basis_angle = 0.0;  // sum over the rounds of ReducedProblem::basis_angle (sparse bases)
  explicit Face(const Problem& p);
  void compose(const ReducedProblem& red);
  [[nodiscard]] BlockMatrix lift_Y(const Problem& p, const BlockMatrix& W) const;
  [[nodiscard]] Vec lift_x(Index m, const Vec& x_reduced) const;
};

// x + sum_k t^(K-k+1) y_k (y_k in the original constraints' indexing) for the smallest t of a
// geometric ladder whose slack X(x_t) = sum x_t,i F_i - F_0 is ⪰ 0 in the original space within
// eps_feas (1 + ||F_0||_F) (Cholesky of X + that shift) while the gap |c'x_t - <F_0, Y>| stays
// within eps_gap (1 + |c'x| + |<F_0, Y>|) (c'y = 0 up to rounding only: QAP needs t ~ 1e9); nullopt
// when no rung qualifies.
std::optional<Vec> lift_into_cone(const Problem& p, const Vec& x, const std::vector<Vec>& y_orig,
                                  const Settings& settings, double dual_objective, double scale, std::string& why);

// The acceptance of a lifted answer (docs/sdp.md "Acceptance of the face's answer").
struct Acceptance {
  bool ok = false;
  std::string checked;  // the numbers, for the message
};
Acceptance accept_lifted(const Problem& p, const Problem& reduced, const Result& r, const Vec& x, const BlockMatrix& Y,
                         const Face& face, const std::vector<ExposingCheck>& checks, const TraceBound& tb,
                         const Settings& settings, FacialReductionRecord& rec);

std::string join(const std::string& a, const std::string& b) { return a.empty() ? b : a + "; " + b; }

std::string dims_of(const Problem& p) {
  std::string dims;
  for (const auto& b : p.blocks) dims += (dims.empty() ? "" : " + ") + std::to_string(b.size);
  return dims;
}

// settings.callback with the iteration numbers shifted by `offset` (nothing when there is none).
std::function<bool(const IterationInfo&)> shifted_callback(const Settings& settings, int offset) {
  if (!settings.callback) return nullptr;
  return [offset, &cb = settings.callback](const IterationInfo& ii) {
    IterationInfo shifted = ii;
    shifted.iteration += offset;
    return cb(shifted);
  };
}

}  // namespace

FacialReductionOutcome solve_on_face(const Problem& p, const Result& failed, const Settings& settings, double elapsed_s,
                                     int first_iteration, bool data_only) {
  FacialReductionOutcome out;
  Timer timer;
  const Index m = p.num_variables();
  FacialReductionRecord rec;
  for (const auto& b : p.blocks) rec.original_dims.push_back(b.size);
  Face face(p);
  Problem cur = p;
  std::vector<ExposingCheck> checks;
  std::vector<Vec> y_orig;  // per round, the exposing vector on the original constraints
  std::optional<TraceBound> tb;  // computed once, at the first optimal reduced run
  auto remaining = [&] { return settings.time_limit_s - elapsed_s - timer.seconds(); };
  for (int round = 0; round < settings.facial_reduction_max && remaining() > 0.0; ++round) {
    const std::string tag = "facial reduction " + std::to_string(round + 1) + ": ";
    // the search may cost at most three times the wall time of the runs before it (>= 0.2 s; its
    // iterations count). (Session 13: once the time, the auxiliary problem of qap9 size, 18-23
    // iterations against the double run's 22, was cut at 11 under a load change: reduced_accuracy.)
    Settings sa = settings;
    sa.time_limit_s = std::min(remaining(), std::max(0.2, 3.0 * (elapsed_s + timer.seconds())));
    sa.callback = shifted_callback(settings, first_iteration + out.iterations);
    ExposingSearch search;
    if (data_only)
      search.y = detail::fr::data_exposing_vector(cur);
    else
      search = search_exposing_vector(cur, sa);
    out.iterations += search.iterations;
    rec.auxiliary_iterations += search.iterations;
    out.runs.push_back({tag + (data_only ? "exposing vector from the data" : "auxiliary problem") + " (m = " +
                            std::to_string(cur.num_variables()) + ")",
                        search.y ? "verified exposing vector" : "no verified exposing vector (" +
                                                                    std::string(coevo::to_string(search.status)) + ")",
                        search.iterations});
    if (search.status == Status::Interrupted) {  // checkpoint: the callback stopped the search
      out.why = join(out.why, "the callback stopped the auxiliary problem");
      out.result = failed;
      out.result.status = Status::Interrupted;
      return out;
    }
    if (!search.y) {
      out.why = join(out.why, "no exposing vector found (auxiliary problem)");
      break;
    }
    ExposingCheck chk = verify_exposing_vector(cur, *search.y);
    if (!chk.valid) {  // (search_exposing_vector returns verified candidates: kept as a guard)
      out.why = join(out.why, "exposing vector refused: " + chk.why);
      break;
    }
    // a face the data expose exactly takes the sparse basis (no dense n^2 x m matrix), else the eigenbasis
    std::optional<ReducedProblem> sparse = detail::fr::reduce_to_sparse_face(cur, *search.y, chk);
    const bool sparse_basis = sparse.has_value();
    if (data_only && !sparse_basis) {
      out.why = join(out.why, "the face the data expose has no sparse basis (not of exact low rank)");
      break;
    }
    const ReducedProblem red = sparse_basis ? std::move(*sparse) : reduce_to_face(cur, chk.V);
    if (!red.valid) {
      out.why = join(out.why, "reduction refused: " + red.why);
      break;
    }
    Vec y_full = Vec::Zero(m);  // the exposing vector in the original constraints' indexing
    for (std::size_t l = 0; l < face.orig_constraint.size(); ++l)
      y_full(face.orig_constraint[l]) = (*search.y)(static_cast<Index>(l));
    y_orig.push_back(std::move(y_full));
    face.compose(red);
    rec.exposing_y.push_back(*search.y);
    rec.certificate_lambda_min = std::min(rec.certificate_lambda_min, chk.lambda_min / chk.lambda_max);
    rec.certificate_c_dot_y = std::max(rec.certificate_c_dot_y, chk.c_dot_y_rel);
    rec.implied_residual = std::max(rec.implied_residual, red.implied_residual);
    rec.reductions = round + 1;
    checks.push_back(chk);
    cur = red.problem;
    // solve the reduced problem (no nested facial reduction: the rounds are this loop)
    Settings st = settings;
    st.facial_reduction = FacialReduction::Off;
    st.time_limit_s = remaining();
    if (!(st.time_limit_s > 0.0)) break;
    if (settings.verbose)
      coevo::log_stream(settings.log) << "    (" << tag << "verified exposing vector, rank " << chk.rank
                                      << ", lambda_min/lambda_max " << fmt("%.2g", chk.lambda_min / chk.lambda_max)
                                      << ", |c'y| " << fmt("%.2g", chk.c_dot_y_rel) << "; solving the reduced problem: m = "
                                      << cur.num_variables() << ", blocks " << dims_of(cur) << ")\n";
    st.callback = shifted_callback(settings, first_iteration + out.iterations);
    Result r = solve(cur, st);
    out.attempted = true;
    if (r.status == Status::Interrupted) {  // the checkpoint in the original space (Y = V W V', x lifted)
      r.Y = face.lift_Y(p, r.Y);
      r.x = face.lift_x(m, r.x);
      r.X = primal_slack(p, r.x);
    }
    out.iterations += r.info.iterations;
    rec.reduced_iterations += r.info.iterations;
    const std::string reduced_name = tag + "reduced problem (" + (sparse_basis ? "sparse basis, " : "") +
                                     "m = " + std::to_string(cur.num_variables()) + ", blocks " +
                                     dims_of(cur) + ")";
    out.runs.push_back({reduced_name, std::string(coevo::to_string(r.status)), r.info.iterations});
    if (r.status == Status::Solved) {
      const BlockMatrix Y = face.lift_Y(p, r.Y);
      Vec x = face.lift_x(m, r.x);
      if (!tb) tb = dual_trace_bound(p);
      const Acceptance acc = accept_lifted(p, cur, r, x, Y, face, checks, *tb, settings, rec);
      if (!acc.ok) {
        out.why = join(out.why, "the reduced run was optimal but its lifted answer was refused: " + acc.checked);
        out.runs.back().outcome = "optimal on the face, refused on the original data";
        out.result = std::move(r);
        out.result.status = Status::NumericalError;
        out.result.facial_reduction = std::move(rec);  // (the refused face's numbers)
        return out;
      }
      std::string dims;
      for (std::size_t k = 0; k < p.blocks.size(); ++k)
        dims += (k ? ", " : "") + std::to_string(p.blocks[k].size) + " -> " + std::to_string(face.V[k].cols());
      // X + t Z along the exposing vectors: (P)'s slack ⪰ 0 in the original space, the gap still
      // within eps_gap, when a t qualifies; else x stays the reduced (P)'s answer (X ⪰ 0 on the face)
      const SolutionCheck before = check_solution(p, x, Y);
      const double obj_scale = 1.0 + std::abs(before.primal_objective) + std::abs(before.dual_objective);
      std::string not_lifted;
      const std::optional<Vec> lifted = lift_into_cone(p, x, y_orig, settings, before.dual_objective, obj_scale, not_lifted);
      if (lifted) x = *lifted;
      const SolutionCheck full = check_solution(p, x, Y);
      Result res;
      res.status = Status::Solved;
      res.message = "optimal on the face exposed by " + std::to_string(rec.reductions) +
                    " verified exposing vector(s) (facial reduction: blocks " + dims + ", m " + std::to_string(m) + " -> " +
                    std::to_string(cur.num_variables()) + "; " + acc.checked + "; certificate lambda_min/lambda_max " +
                    fmt("%.2g", rec.certificate_lambda_min) + ", |c'y| " + fmt("%.2g", rec.certificate_c_dot_y) +
                    (lifted ? "; x lifted along the exposing vector(s): X = sum x_i F_i - F_0 is psd, cone violation " +
                                  fmt("%.2g", full.primal_cone_violation)
                            : "; x solves the reduced (P): X is psd on the face only (not lifted: " + not_lifted + ")") +
                    "; reduced run: " + r.message + ")";
      res.info = r.info;  // the objectives and the gap on the original data, the rest from the reduced run
      res.info.iterations = out.iterations;
      res.info.facial_reductions = rec.reductions;
      // lifted: X ⪰ 0 in the original space (its cone violation); else of the reduced (P): X ⪰ 0 on the face only
      res.info.primal_infeasibility = lifted ? full.primal_cone_violation : rec.reduced_slack_residual;
      res.info.dual_infeasibility = full.dual_equation_residual;
      res.x = std::move(x);
      res.X = primal_slack(p, res.x);  // the original slack (FacialReductionRecord)
      res.Y = Y;
      res.info.primal_objective = full.primal_objective;
      res.info.dual_objective = full.dual_objective;
      res.info.rel_gap = full.rel_gap;
      rec.x_lifted = lifted.has_value();
      res.facial_reduction = std::move(rec);
      out.result = std::move(res);
      out.why = "optimal on the face";
      return out;
    }
    const bool again = r.status == Status::AlmostSolved || r.status == Status::Stalled || r.status == Status::NumericalError;
    out.why = join(out.why, "reduced run " + std::to_string(round + 1) + ": " + std::string(coevo::to_string(r.status)));
    out.result = std::move(r);
    if (!again) break;
  }
  if (out.result.status == Status::Unsolved) out.result.status = failed.status;
  return out;
}

namespace {

Face::Face(const Problem& p) {
  const std::size_t K = p.blocks.size();
  V.resize(K);
  orig_block.resize(K);
  for (std::size_t k = 0; k < K; ++k) {
    V[k] = Mat::Identity(p.blocks[k].size, p.blocks[k].size);
    orig_block[k] = k;
  }
  for (Index i = 0; i < p.num_variables(); ++i) orig_constraint.push_back(i);
}

void Face::compose(const ReducedProblem& red) {
  std::vector<std::size_t> next_orig;
  for (std::size_t cb = 0; cb < orig_block.size(); ++cb) {
    const std::size_t ob = orig_block[cb];
    V[ob] = Mat(V[ob] * red.V[cb]);
    if (red.block_of[cb] >= 0) next_orig.push_back(ob);
  }
  std::vector<Index> next_constraint;
  for (Index kidx : red.kept) next_constraint.push_back(orig_constraint[static_cast<std::size_t>(kidx)]);
  orig_block = std::move(next_orig);
  orig_constraint = std::move(next_constraint);
  basis_angle += red.basis_angle;
}

BlockMatrix Face::lift_Y(const Problem& p, const BlockMatrix& W) const {
  BlockMatrix Y = BlockMatrix::zeros(p.blocks);
  for (std::size_t cb = 0; cb < orig_block.size(); ++cb) {
    const std::size_t ob = orig_block[cb];
    if (p.blocks[ob].kind == BlockKind::Dense)
      Y.blocks[ob] = V[ob] * W.blocks[cb] * V[ob].transpose();
    else
      Y.blocks[ob] = V[ob] * W.blocks[cb];
  }
  return Y;
}

Vec Face::lift_x(Index m, const Vec& x_reduced) const {
  Vec x = Vec::Zero(m);
  for (std::size_t l = 0; l < orig_constraint.size(); ++l) x(orig_constraint[l]) = x_reduced(static_cast<Index>(l));
  return x;
}

std::optional<Vec> lift_into_cone(const Problem& p, const Vec& x, const std::vector<Vec>& y_orig,
                                  const Settings& settings, double dual_objective, double scale, std::string& why) {
  why = "no exposing vector";
  if (y_orig.empty()) return std::nullopt;
  double f0 = 0.0;
  for (const Entry& e : p.F[0]) f0 += (e.row == e.col ? 1.0 : 2.0) * e.value * e.value;
  const double shift = settings.eps_feas * (1.0 + std::sqrt(f0));
  auto psd_within = [&](const Vec& xt) {
    const BlockMatrix X = primal_slack(p, xt);
    for (std::size_t k = 0; k < p.blocks.size(); ++k) {
      if (p.blocks[k].kind != BlockKind::Dense) {
        if (X.blocks[k].size() > 0 && X.blocks[k].minCoeff() < -shift) return false;
        continue;
      }
      Mat S = 0.5 * (X.blocks[k] + X.blocks[k].transpose());
      S.diagonal().array() += shift;
      if (Eigen::LLT<Mat>(S).info() != Eigen::Success) return false;
    }
    return true;
  };
  if (psd_within(x)) return x;
  double xs = 1.0, ys = 0.0;  // t starts at max(1, |x|_inf) / max |y|: the ladder climbs from x's scale
  for (const Vec& y : y_orig) ys = std::max(ys, y.cwiseAbs().maxCoeff());
  if (x.size() > 0) xs = std::max(1.0, x.cwiseAbs().maxCoeff());
  why = "the exposing vectors are zero";
  if (!(ys > 0.0)) return std::nullopt;
  const std::size_t K = y_orig.size();
  why = "no t up to " + fmt("%.2g", 1e12 * xs / ys) + " gives a psd X";
  auto at = [&](double t) {
    Vec xt = x;
    double w = t;
    for (std::size_t k = K; k-- > 0;) {  // the first round gets the largest weight t^K
      xt += w * y_orig[k];
      w *= t;
    }
    return xt;
  };
  auto gap_ok = [&](const Vec& xt) { return std::abs(p.c.dot(xt) - dual_objective) <= settings.eps_gap * scale; };
  for (double t = xs / ys; t <= 1e12 * xs / ys; t *= 8.0) {
    const Vec xt = at(t);
    if (!xt.allFinite()) return std::nullopt;
    if (!gap_ok(xt)) {
      why = "at t = " + fmt("%.2g", t) + " the cost moves by " + fmt("%.2g", std::abs(p.c.dot(xt - x))) +
            " (c'y is not 0 to that accuracy) and the gap passes the tolerance before X is psd";
      return std::nullopt;
    }
    if (!psd_within(xt)) continue;
    // (confirmed by the eigenvalues check_solution uses: at t^K ~ 1e12 the Cholesky test alone can pass
    // on rounding noise of X's size; a multi-round face's lift then failed the check)
    double best = lambda_min(p.blocks, primal_slack(p, xt));
    if (best < -shift) {
      why = "at t = " + fmt("%.2g", t) + " the Cholesky test passes but lambda_min(X) < -" + fmt("%.2g", shift) +
            " (rounding of X's size)";
      return std::nullopt;
    }
    // up to two rungs more while lambda_min(X) grows and the gap holds: the coupling of the face with
    // the range of Z, B (C + t Lambda)^{-1} B', falls like 1/t (a margin beyond the shift)
    Vec chosen = xt;
    for (int extra = 0; extra < 2 && best < 0.0; ++extra) {
      t *= 8.0;
      const Vec xu = at(t);
      if (!xu.allFinite() || !gap_ok(xu)) break;
      const double lm = lambda_min(p.blocks, primal_slack(p, xu));
      if (!(lm > best)) break;
      best = lm;
      chosen = xu;
    }
    return chosen;
  }
  return std::nullopt;
}

double spectral_norm(const Mat& A) {
  if (A.size() == 0) return 0.0;
  Eigen::SelfAdjointEigenSolver<Mat> es(Mat(A.transpose() * A), Eigen::EigenvaluesOnly);
  return es.info() == Eigen::Success ? std::sqrt(std::max(0.0, es.eigenvalues().maxCoeff()))
                                     : std::numeric_limits<double>::infinity();
}

// The acceptance rule. Proven from the data: every feasible Y of (D) has tr Y <= T (dual_trace_bound)
// and, per round, <Z, Y> = c'y with Z ⪰ lambda_min I, so its mass off the face is at most
// sum (|c'y| + max(0, -lambda_min) T) / lambda_min_range (off_face_mass_bound). The value's miss
// is bounded to first order in the certificate's error: if an exact certificate lies within
// delta = max(null_spread, -lambda_min) (+ |c'y| / T) of Z, the true face is at an angle
// theta <= sum delta / lambda_min_range of V (Davis-Kahan), and for every Y' = V' W V'' on it
// c'x - <F_0, Y'> = <X, Y'> >= -(a + 2 theta ||B||_2 + theta^2 ||X||_2) T, with X the lifted slack,
// a = max(0, -lambda_min(V'XV)) and B = (I - VV') X V (value_miss_bound). Refused when that bound
// passes eps_gap x (1 + |c'x| + |<F_0, Y>|) and when there is no trace bound. (No refutation by the
// Y's of the runs before: on a problem without a strictly feasible Y, a Y with equation residual
// eps can beat the optimum by ~sqrt(eps); docs/sdp.md "Acceptance of the face's answer".)
Acceptance accept_lifted(const Problem& p, const Problem& reduced, const Result& r, const Vec& x, const BlockMatrix& Y,
                         const Face& face, const std::vector<ExposingCheck>& checks, const TraceBound& tb,
                         const Settings& settings, FacialReductionRecord& rec) {
  Acceptance acc;
  const std::size_t K = p.blocks.size();
  const SolutionCheck full = check_solution(p, x, Y);
  const SolutionCheck onface = check_solution(reduced, r.x, r.Y, &r.X);
  rec.reduced_primal_cone_violation = onface.primal_cone_violation;
  rec.reduced_rel_gap = onface.rel_gap;
  rec.reduced_slack_residual = onface.slack_residual;
  rec.constraints_kept = reduced.num_variables();
  rec.face_dims.clear();
  rec.V.clear();
  for (std::size_t k = 0; k < K; ++k) {  // (an orthonormal basis of the face: a sparse basis is not one)
    rec.face_dims.push_back(face.V[k].cols());
    const Mat& Vk = face.V[k];
    const Index r = Vk.cols();
    const bool orthonormal =
        (Mat(Vk.transpose() * Vk) - Mat::Identity(r, r)).norm() <= 1e-12 * (1.0 + static_cast<double>(r));
    rec.V.push_back(orthonormal ? Vk : Mat(Eigen::HouseholderQR<Mat>(Vk).householderQ() * Mat::Identity(Vk.rows(), r)));
  }
  const double trY = detail::fr::block_trace(p, Y);
  rec.face_residual_bound = 0.0;
  for (const ExposingCheck& c : checks)
    rec.face_residual_bound += (std::abs(c.c_dot_y) / std::max(trY, 1e-300) + c.null_spread) / c.lambda_min_range;
  // the trace bound, the mass off the face and the face's angle
  const double T = tb.valid ? tb.bound : std::numeric_limits<double>::infinity();
  rec.trace_bound = T;
  rec.off_face_mass_bound = 0.0;
  rec.face_angle_bound = face.basis_angle;  // a sparse basis's own angle to the verified face
  for (const ExposingCheck& c : checks) {
    const double neg = std::max(0.0, -c.lambda_min);
    rec.off_face_mass_bound += (std::abs(c.c_dot_y) + neg * T) / c.lambda_min_range;
    rec.face_angle_bound += (std::max(c.null_spread, neg) + (T > 0.0 ? std::abs(c.c_dot_y) / T : 0.0)) / c.lambda_min_range;
  }
  // the value the face can miss: ||B||_2 and ||X||_2 of the lifted slack, per block
  const BlockMatrix X = primal_slack(p, x);
  double nB = 0.0, nX = 0.0;
  for (std::size_t k = 0; k < K; ++k) {
    if (p.blocks[k].kind != BlockKind::Dense) {  // V selects entries: X V has no part off the face
      nX = std::max(nX, X.blocks[k].cwiseAbs().maxCoeff());
      continue;
    }
    const Mat& Vk = rec.V[k];
    const Mat XV = X.blocks[k] * Vk;
    nB = std::max(nB, spectral_norm(XV - Vk * (Vk.transpose() * XV)));
    nX = std::max(nX, spectral_norm(X.blocks[k]));
  }
  const double a = std::max(0.0, -onface.min_lambda_X);
  const double th = rec.face_angle_bound;
  rec.value_miss_bound = T > 0.0 ? (a + 2.0 * th * nB + th * th * nX) * T : 0.0;
  const double scale = 1.0 + std::abs(full.primal_objective) + std::abs(full.dual_objective);
  acc.ok = tb.valid && rec.value_miss_bound <= settings.eps_gap * scale &&
           rec.face_residual_bound <= settings.eps_feas && full.dual_equation_residual <= settings.eps_feas &&
           full.dual_cone_violation <= settings.eps_feas && full.rel_gap <= settings.eps_gap &&
           onface.primal_cone_violation <= settings.eps_feas && onface.slack_residual <= settings.eps_feas &&
           onface.rel_gap <= settings.eps_gap;
  acc.checked = (tb.valid ? "trace bound " + fmt("%.3g", T) : "no trace bound (" + tb.why + ")") + ", off-face mass <= " +
                fmt("%.2g", rec.off_face_mass_bound) + ", face angle <= " + fmt("%.2g", th) + ", value miss <= " +
                fmt("%.2g", rec.value_miss_bound) + " (tolerance " + fmt("%.2g", settings.eps_gap * scale) + ")" +
                ", (D) residual " + fmt("%.2g", full.dual_equation_residual) + ", lambda_min(Y) " +
                fmt("%.2g", full.min_lambda_Y) + ", gap " + fmt("%.2g", full.rel_gap) +
                "; reduced (P): V'XV cone violation " + fmt("%.2g", onface.primal_cone_violation) + ", slack residual " +
                fmt("%.2g", onface.slack_residual);
  return acc;
}

}  // namespace

}  // namespace coevo::sdp
