// Projections through Ipopt: ConvexSet::project (gne/sets.hpp) and project_with_ipopt
// (gne/ipopt_projection.hpp).
#include "coevo/gne/ipopt_projection.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <bit>
#include <cmath>

#include "coevo/core/errors.hpp"
#include "coevo/nlp/ipopt.hpp"

namespace coevo::gne {

namespace {

// One smooth constraint lo <= c(y) <= hi of the projection NLP.
struct Row {
  std::function<double(const Vec&)> value;
  std::function<void(const Vec&, Vec&)> gradient;  // full-size gradient
  std::function<void(const Vec&, Mat&)> hessian;   // full-size, may be empty (linear rows: zero)
  bool linear = false;
  double lo = -nlp::infinity, hi = 0.0;
};

// Hessian of a row: its own callback, zero for linear rows, else central differences of the gradient.
Mat row_hessian(const Row& r, const Vec& y) {
  const Index p = y.size();
  Mat H = Mat::Zero(p, p);
  if (r.linear) return H;
  if (r.hessian) {
    r.hessian(y, H);
    return H;
  }
  Vec gp, gm, yy = y;
  for (Index j = 0; j < p; ++j) {
    const double h = 1e-6 * std::max(1.0, std::abs(y(j)));
    yy(j) = y(j) + h;
    r.gradient(yy, gp);
    yy(j) = y(j) - h;
    r.gradient(yy, gm);
    yy(j) = y(j);
    H.col(j) = (gp - gm) / (2 * h);
  }
  return 0.5 * (H + H.transpose());
}

// Ipopt relaxes every bound by bound_relax_factor (1e-8) and stops at its tolerance; a few Newton
// steps on the KKT system of the active constraints (identified from Ipopt's answer) make the
// projection exact to rounding:  y - z + sum_k lambda_k grad c_k(y) = 0,  c_k(y) = bound_k,
// with variables at an active box bound held fixed. Kept only if it is feasible and the
// multipliers keep their signs; otherwise Ipopt's point stands.
// Newton on the KKT system of the projection with the active rows `act` (upper bounds, or
// equalities) and the variables at a box bound held fixed. True if the result is feasible and the
// inequality multipliers are >= 0 (then y, lam are overwritten).
bool polish_with(const Vec& z, const Vec& lo, const Vec& hi, const std::vector<Row>& rows, const std::vector<Index>& act,
                 const Vec& lam0, Vec& y, Vec& lam) {
  const Index p = y.size(), m = static_cast<Index>(rows.size());
  std::vector<Index> fr;  // free variables
  Vec yn = y;
  for (Index j = 0; j < p; ++j) {
    const double sc = 1e-7 * std::max(1.0, std::abs(y(j)));
    if (std::abs(y(j) - lo(j)) <= sc) yn(j) = lo(j);
    else if (std::abs(y(j) - hi(j)) <= sc) yn(j) = hi(j);
    else fr.push_back(j);
  }
  const Index nf = static_cast<Index>(fr.size()), na = static_cast<Index>(act.size());
  Vec lA(na);
  for (Index a = 0; a < na; ++a) lA(a) = std::max(0.0, lam0(act[static_cast<std::size_t>(a)]));
  for (int it = 0; it < 10; ++it) {
    Mat K = Mat::Zero(nf + na, nf + na);
    Vec rhs(nf + na);
    Vec grad = yn - z;
    Mat Hs = Mat::Identity(p, p);
    Mat J(na, p);
    Vec gk;
    for (Index a = 0; a < na; ++a) {
      const Row& r = rows[static_cast<std::size_t>(act[static_cast<std::size_t>(a)])];
      r.gradient(yn, gk);
      J.row(a) = gk.transpose();
      grad += lA(a) * gk;
      if (!r.linear) Hs += lA(a) * row_hessian(r, yn);
    }
    for (Index i = 0; i < nf; ++i) {
      rhs(i) = -grad(fr[static_cast<std::size_t>(i)]);
      for (Index j = 0; j < nf; ++j) K(i, j) = Hs(fr[static_cast<std::size_t>(i)], fr[static_cast<std::size_t>(j)]);
      for (Index a = 0; a < na; ++a) K(i, nf + a) = K(nf + a, i) = J(a, fr[static_cast<std::size_t>(i)]);
    }
    for (Index a = 0; a < na; ++a) {
      const Row& r = rows[static_cast<std::size_t>(act[static_cast<std::size_t>(a)])];
      rhs(nf + a) = -(r.value(yn) - r.hi);
    }
    if (rhs.size() == 0 || rhs.cwiseAbs().maxCoeff() <= 1e-15 * std::max(1.0, z.cwiseAbs().maxCoeff())) break;
    const Vec step = K.fullPivLu().solve(rhs);
    if (!step.allFinite()) return false;
    for (Index i = 0; i < nf; ++i) yn(fr[static_cast<std::size_t>(i)]) += step(i);
    lA += step.tail(na);
  }
  if (!yn.allFinite() || !lA.allFinite()) return false;
  for (Index j = 0; j < p; ++j)
    if (yn(j) < lo(j) || yn(j) > hi(j)) return false;
  for (Index k = 0; k < m; ++k) {
    const Row& r = rows[static_cast<std::size_t>(k)];
    const double v = r.value(yn), sc = 1e-12 * std::max(1.0, std::abs(r.hi));
    if (!(v <= r.hi + sc && v >= r.lo - sc)) return false;  // NaN fails
  }
  for (Index a = 0; a < na; ++a) {
    const Row& r = rows[static_cast<std::size_t>(act[static_cast<std::size_t>(a)])];
    if (r.lo != r.hi && lA(a) < 0) return false;
  }
  // box multipliers: the gradient on the fixed variables must push against the bound
  Vec g = yn - z;
  Vec gk;
  for (Index a = 0; a < na; ++a) {
    rows[static_cast<std::size_t>(act[static_cast<std::size_t>(a)])].gradient(yn, gk);
    g += lA(a) * gk;
  }
  for (Index j = 0; j < p; ++j) {
    if (std::find(fr.begin(), fr.end(), j) != fr.end()) continue;
    if (yn(j) == lo(j) && g(j) < -1e-12 * std::max(1.0, std::abs(z(j)))) return false;
    if (yn(j) == hi(j) && g(j) > 1e-12 * std::max(1.0, std::abs(z(j)))) return false;
  }
  // the Newton iteration converged: stationarity on the free variables and the active rows at
  // their bounds (10 iterations that did not converge certify nothing)
  const double scale = std::max({1.0, z.cwiseAbs().maxCoeff(), yn.cwiseAbs().maxCoeff()});
  for (Index f : fr)
    if (!(std::abs(g(f)) <= 1e-11 * scale)) return false;
  for (Index a = 0; a < na; ++a) {
    const Row& r = rows[static_cast<std::size_t>(act[static_cast<std::size_t>(a)])];
    if (!(std::abs(r.value(yn) - r.hi) <= 1e-11 * std::max(1.0, std::abs(r.hi)))) return false;
  }
  y = yn;
  lam = Vec::Zero(m);
  for (Index a = 0; a < na; ++a) lam(act[static_cast<std::size_t>(a)]) = lA(a);
  return true;
}

// Ipopt relaxes every bound by bound_relax_factor (1e-8) and stops at its tolerance: Newton on the
// KKT system of a guessed active set makes the projection exact to rounding. Guesses, in order:
// rows near or beyond their bound, rows with a positive Ipopt multiplier, no row. The first
// guess giving a feasible point with multipliers of the right sign is kept (such a point is the
// projection: the KKT conditions of a convex problem are sufficient); otherwise Ipopt's stands.
// True when a guess was kept (the projection is then certified by its KKT conditions).
bool polish(const Vec& z, const Vec& lo, const Vec& hi, const std::vector<Row>& rows, Vec& y, Vec& lam) {
  const Index m = static_cast<Index>(rows.size());
  std::vector<Index> none, at_z, near, pos;
  for (Index k = 0; k < m; ++k) {
    const Row& r = rows[static_cast<std::size_t>(k)];
    if (r.lo == r.hi) {
      for (auto* v : {&none, &at_z, &near, &pos}) v->push_back(k);
      continue;
    }
    const double v = r.value(y), sc = 1e-6 * std::max(1.0, std::abs(r.hi));
    const bool viol_z = r.value(z) > r.hi;
    if (viol_z || v >= r.hi - sc) at_z.push_back(k);
    if (v >= r.hi - sc) near.push_back(k);
    if (lam(k) > 1e-9 && v >= r.hi - sc) pos.push_back(k);
  }
  // z itself when feasible; else the rows violated at z (plus those Ipopt found active), ...
  const Vec zc = z.cwiseMax(lo).cwiseMin(hi);
  Vec yz = zc;
  if (polish_with(z, lo, hi, rows, none, lam, yz, lam)) {
    y = yz;
    return true;
  }
  // Subsets of the candidate inequality rows (violated at z or near their bound at Ipopt's
  // point), smallest first, when there are 2 to 6 of them: a KKT point on the smallest set is
  // the projection, and the order matters on degenerate sets (LICQ fails, e.g. two quadratic
  // constraints tangent at the projection): there a larger set also passes the KKT test in
  // floating point, at a point off by O(distance to the tangency), because the constraint
  // values cannot see second-order differences.
  std::vector<Index> eq, cand;
  for (Index k = 0; k < m; ++k) {
    const Row& r = rows[static_cast<std::size_t>(k)];
    if (r.lo == r.hi) eq.push_back(k);
    else if (std::find(at_z.begin(), at_z.end(), k) != at_z.end()) cand.push_back(k);
  }
  // Among the sets that pass, the point violating the rows least is kept (the first one that
  // violates none ends the search).
  const int c = static_cast<int>(cand.size());
  if (c >= 2 && c <= 6) {
    auto violation = [&](const Vec& v) {
      double worst = 0.0;
      for (const Row& r : rows) worst = std::max(worst, (r.value(v) - r.hi) / std::max(1.0, std::abs(r.hi)));
      return worst;
    };
    bool found = false;
    double best = 0.0;
    Vec best_y, best_lam;
    for (int size = 1; size <= c; ++size)
      for (unsigned mask = 1; mask < (1u << c); ++mask) {
        if (std::popcount(mask) != size) continue;
        std::vector<Index> act = eq;
        for (int b = 0; b < c; ++b)
          if (mask & (1u << b)) act.push_back(cand[static_cast<std::size_t>(b)]);
        std::sort(act.begin(), act.end());
        Vec yt = y, lt = lam;
        if (!polish_with(z, lo, hi, rows, act, lam, yt, lt)) continue;
        const double v = violation(yt);
        if (!found || v < best) found = true, best = v, best_y = yt, best_lam = lt;
        if (best <= 0.0) break;
      }
    if (found) y = best_y, lam = best_lam;
    return found;
  }
  for (const auto* act : {&at_z, &near, &pos})
    if (polish_with(z, lo, hi, rows, *act, lam, y, lam)) return true;
  return false;
}

IpoptProjection run(const Vec& z, const Vec& lo, const Vec& hi, const std::vector<Row>& rows, double tol) {
  const Index p = z.size(), m = static_cast<Index>(rows.size());
  nlp::Problem P;
  P.x_lower = lo;
  P.x_upper = hi;
  P.g_lower.resize(m);
  P.g_upper.resize(m);
  bool all_hess = true;
  for (Index k = 0; k < m; ++k) {
    P.g_lower(k) = rows[static_cast<std::size_t>(k)].lo;
    P.g_upper(k) = rows[static_cast<std::size_t>(k)].hi;
    if (!rows[static_cast<std::size_t>(k)].linear && !rows[static_cast<std::size_t>(k)].hessian) all_hess = false;
  }
  P.objective = [&z](const Vec& y) { return 0.5 * (y - z).squaredNorm(); };
  P.gradient = [&z](const Vec& y, Vec& g) { g = y - z; };
  P.constraints = [&rows](const Vec& y, Vec& g) {
    g.resize(static_cast<Index>(rows.size()));
    for (std::size_t k = 0; k < rows.size(); ++k) g(static_cast<Index>(k)) = rows[k].value(y);
  };
  P.jacobian = [&rows, p](const Vec& y, Mat& J) {
    J.resize(static_cast<Index>(rows.size()), p);
    Vec g;
    for (std::size_t k = 0; k < rows.size(); ++k) {
      rows[k].gradient(y, g);
      J.row(static_cast<Index>(k)) = g.transpose();
    }
  };
  if (all_hess)
    P.hessian = [&rows, p](const Vec& y, double s, const Vec& lam, Mat& H) {
      H = s * Mat::Identity(p, p);
      Mat Hk;
      for (std::size_t k = 0; k < rows.size(); ++k)
        if (!rows[k].linear && lam(static_cast<Index>(k)) != 0.0) {
          rows[k].hessian(y, Hk);
          H += lam(static_cast<Index>(k)) * Hk;
        }
    };
  // The projection is the answer only when it is certified: Ipopt's Solve_Succeeded, or the KKT
  // conditions verified by the polish whatever Ipopt's status (at a projection's fixed point
  // Ipopt often stops at "acceptable level" or its iteration limit at tol 1e-12, or fails in
  // the restoration phase, while its point is as good as it gets). Attempts: Ipopt at `tol`
  // from clamp(z); then from its last finite point at tol >= 1e-8 with a larger iteration
  // budget; after each, the polish (from Ipopt's point and multipliers, or from clamp(z) with
  // zero multipliers when Ipopt returned nothing usable).
  const Vec zc = z.cwiseMax(lo).cwiseMin(hi);
  IpoptProjection out;
  out.y = zc;
  for (int attempt = 0; attempt < 2; ++attempt) {
    nlp::Settings ns;
    ns.tol = attempt == 0 ? tol : std::max(tol, 1e-8);
    ns.max_iter = attempt == 0 ? 500 : 3000;
    const Vec y0 = attempt == 0 || !out.y.allFinite() ? zc : out.y;
    const nlp::Result r = nlp::solve(P, y0, ns);
    out.status = r.status;
    out.message = r.message;
    out.iterations += r.iterations;
    const bool have = r.x.size() == p && r.x.allFinite() && r.lambda.size() == m && r.lambda.allFinite();
    out.y = have ? r.x : zc;
    out.lambda = have ? r.lambda : Vec::Zero(m);  // all rows; the caller slices
    if (polish(z, lo, hi, rows, out.y, out.lambda)) {
      if (out.status != Status::Solved)
        out.message += "; the point is the projection: its KKT conditions were verified after the active-set polish";
      out.status = Status::Solved;
      return out;
    }
    if (out.status == Status::Solved) return out;
    if (!have) out.lambda = Vec::Zero(m);
  }
  return out;
}

}  // namespace

void ConvexSet::project(const ConstRef& z, VecRef out) const {
  const Index n = dimension();
  std::vector<Row> rows;
  for (const auto& g : inequalities) {
    Row r;
    r.value = g.value;
    r.gradient = g.gradient;
    if (g.hessian) r.hessian = g.hessian;
    rows.push_back(std::move(r));
  }
  if (rows.empty()) {  // just a box
    box.project(z, out);
    return;
  }
  const Vec zz = z;
  IpoptProjection r = run(zz, box.lower, box.upper, rows, tol);
  (void)n;
  out = r.y;
}

IpoptProjection project_with_ipopt(const ProductSet& Y, const SharedConstraints& S, const Vec& x, const Vec& z, double tol) {
  const Index p = Y.dimension();
  if (z.size() != p) throw invalid_input("project_with_ipopt: z must have size " + std::to_string(p));
  Vec lo = Vec::Constant(p, -nlp::infinity), hi = Vec::Constant(p, nlp::infinity);
  std::vector<Row> rows;
  // shared linear inequalities, equalities, nonlinear: first, so that the multipliers are sliced easily
  Vec rhs, rhs_eq;
  S.rhs(x, rhs);
  S.rhs_eq(x, rhs_eq);
  const Eigen::SparseMatrix<double, Eigen::RowMajor, int> C = S.C, Ceq = S.C_eq;
  auto linear_row = [p](const Eigen::SparseMatrix<double, Eigen::RowMajor, int>& M, Index k, double l, double u) {
    Row r;
    const Vec a = M.row(k).transpose();
    r.value = [a](const Vec& y) { return a.dot(y); };
    r.gradient = [a](const Vec&, Vec& g) { g = a; };
    r.linear = true;
    r.lo = l, r.hi = u;
    (void)p;
    return r;
  };
  for (Index k = 0; k < S.rows(); ++k) rows.push_back(linear_row(C, k, -nlp::infinity, rhs(k)));
  for (Index k = 0; k < S.rows_eq(); ++k) rows.push_back(linear_row(Ceq, k, rhs_eq(k), rhs_eq(k)));
  for (const auto& g : S.nonlinear) {
    Row r;
    r.value = [g, x](const Vec& y) { return g.value(y, x); };
    r.gradient = [g, x](const Vec& y, Vec& gr) { g.gradient(y, x, gr); };
    rows.push_back(std::move(r));
  }
  // local sets
  LinearRows lr;
  for (Index b = 0; b < Y.num_blocks(); ++b) {
    const Index o = Y.offset(b), n = dimension(Y.block(b));
    std::visit(
        [&](const auto& s) {
          using T = std::decay_t<decltype(s)>;
          if constexpr (std::is_same_v<T, Box>) {
            lo.segment(o, n) = s.lower;
            hi.segment(o, n) = s.upper;
          } else if constexpr (std::is_same_v<T, Orthant>) {
            lo.segment(o, n).setZero();
          } else if constexpr (std::is_same_v<T, Ball>) {
            Row r;
            const Vec c = s.center;
            const double rad = s.radius;
            r.value = [c, o, n, rad](const Vec& y) { return (y.segment(o, n) - c).squaredNorm() - rad * rad; };
            r.gradient = [c, o, n, p](const Vec& y, Vec& g) {
              g = Vec::Zero(p);
              g.segment(o, n) = 2 * (y.segment(o, n) - c);
            };
            r.hessian = [o, n, p](const Vec&, Mat& H) {
              H = Mat::Zero(p, p);
              H.block(o, o, n, n).diagonal().setConstant(2.0);
            };
            rows.push_back(std::move(r));
          } else if constexpr (std::is_same_v<T, ConvexSet>) {
            lo.segment(o, n) = s.box.lower;
            hi.segment(o, n) = s.box.upper;
            for (const auto& g : s.inequalities) {
              Row r;
              r.value = [g, o, n](const Vec& y) { return g.value(Vec(y.segment(o, n))); };
              r.gradient = [g, o, n, p](const Vec& y, Vec& gr) {
                Vec gl;
                g.gradient(Vec(y.segment(o, n)), gl);
                gr = Vec::Zero(p);
                gr.segment(o, n) = gl;
              };
              if (g.hessian)
                r.hessian = [g, o, n, p](const Vec& y, Mat& H) {
                  Mat Hl;
                  g.hessian(Vec(y.segment(o, n)), Hl);
                  H = Mat::Zero(p, p);
                  H.block(o, o, n, n) = Hl;
                };
              rows.push_back(std::move(r));
            }
          } else {
            s.append_rows(o, lr, Y.name(b));
          }
        },
        Y.block(b));
  }
  if (!lr.h.empty()) {
    Eigen::SparseMatrix<double, Eigen::RowMajor, int> G(static_cast<Index>(lr.h.size()), p);
    G.setFromTriplets(lr.G.begin(), lr.G.end());
    for (Index k = 0; k < G.rows(); ++k) rows.push_back(linear_row(G, k, -nlp::infinity, lr.h[static_cast<std::size_t>(k)]));
  }
  if (!lr.h_eq.empty()) {
    Eigen::SparseMatrix<double, Eigen::RowMajor, int> G(static_cast<Index>(lr.h_eq.size()), p);
    G.setFromTriplets(lr.G_eq.begin(), lr.G_eq.end());
    for (Index k = 0; k < G.rows(); ++k)
      rows.push_back(linear_row(G, k, lr.h_eq[static_cast<std::size_t>(k)], lr.h_eq[static_cast<std::size_t>(k)]));
  }
  IpoptProjection out;
  if (rows.empty()) {
    out.y = z.cwiseMax(lo).cwiseMin(hi);
    out.status = Status::Solved;
    out.message = "box projection";
  } else {
    out = run(z, lo, hi, rows, tol);
  }
  const Vec all = out.lambda;
  const Index l = S.rows(), le = S.rows_eq(), lnl = static_cast<Index>(S.nonlinear.size());
  out.lambda = all.size() >= l ? Vec(all.head(l)) : Vec::Zero(l);
  out.mu = all.size() >= l + le ? Vec(all.segment(l, le)) : Vec::Zero(le);
  out.lambda_nl = all.size() >= l + le + lnl ? Vec(all.segment(l + le, lnl)) : Vec::Zero(lnl);
  return out;
}

}  // namespace coevo::gne
