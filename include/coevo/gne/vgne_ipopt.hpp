// Double only. The v-GNE of an AFFINE game over a polyhedral K(x) = {G y <= h, G_eq y = h_eq} (local rows and
// shared rows together) as ONE problem for Ipopt: the VI's KKT system written as the convex QP
//   min_{y, lambda, mu}  y'M y + q'y + h'lambda + h_eq'mu
//   s.t.  M y + q + G'lambda + G_eq'mu = 0,   G y <= h,   G_eq y = h_eq,   lambda >= 0,
// whose objective equals lambda'(h - G y) + mu'(h_eq - G_eq y) >= 0 on the feasible set and is
// zero exactly at the KKT points (M monotone makes it convex). This is the "Ipopt route" the
// benchmark compares against, and an independent reference for the tests.
#pragma once
#include <string>

#include "coevo/core/errors.hpp"
#include "coevo/core/status.hpp"
#include "coevo/core/types.hpp"
#include "coevo/gne/feasible_projection.hpp"
#include "coevo/gne/game.hpp"

namespace coevo::gne {

struct VgneKktResult {
  Status status = Status::Unsolved;
  std::string message;
  Vec y, lambda_shared, mu_shared;
  int iterations = 0;
  double time_s = 0.0;
};

/// F(y) = M y + q over {G y <= h, G_eq y = h_eq}; the first `shared_rows` rows of G (and
/// `shared_rows_eq` of G_eq) are the shared constraints whose multipliers are returned.
VgneKktResult solve_affine_vi_ipopt(const Mat& M, const Vec& q, const Mat& G, const Vec& h, const Mat& G_eq,
                                    const Vec& h_eq, Index shared_rows, Index shared_rows_eq, double tol = 1e-12);

/// The same for a game whose F(., x) is affine in y (M is assembled from p + 1 evaluations of F)
/// and whose local sets are polyhedral. Throws invalid_input otherwise.
template <Game G>
VgneKktResult solve_vgne_kkt_ipopt(const G& game, const Vec& x, double tol = 1e-12) {
  const Index p = game.dimension();
  const SharedConstraints& S = game.shared_constraints();
  if (!game.local_set().is_polyhedral() || !S.nonlinear.empty())
    throw invalid_input("solve_vgne_kkt_ipopt: needs polyhedral local sets and linear shared constraints");
  Vec F0, F1;
  const Vec y0 = Vec::Zero(p);
  game.pseudo_gradient(y0, x, F0);
  Mat M(p, p);
  for (Index k = 0; k < p; ++k) {
    Vec e = y0;
    e(k) = 1.0;
    game.pseudo_gradient(e, x, F1);
    M.col(k) = F1 - F0;
  }
  {  // affinity check at a second point
    Vec yt = Vec::LinSpaced(p, -1.0, 2.0);
    game.pseudo_gradient(yt, x, F1);
    if ((F1 - F0 - M * yt).norm() > 1e-8 * std::max(1.0, F1.norm()))
      throw invalid_input("solve_vgne_kkt_ipopt: F(., x) is not affine in y");
  }
  LinearRows lr;
  game.local_set().append_rows(lr);
  Vec rhs, rhs_eq;
  S.rhs(x, rhs);
  S.rhs_eq(x, rhs_eq);
  const Index l = S.rows(), le = S.rows_eq(), ll = static_cast<Index>(lr.h.size()), lle = static_cast<Index>(lr.h_eq.size());
  Mat Gm = Mat::Zero(l + ll, p), Ge = Mat::Zero(le + lle, p);
  if (l) Gm.topRows(l) = Mat(S.C);
  if (le) Ge.topRows(le) = Mat(S.C_eq);
  for (const auto& t : lr.G) Gm(l + t.row(), t.col()) += t.value();
  for (const auto& t : lr.G_eq) Ge(le + t.row(), t.col()) += t.value();
  Vec h(l + ll), he(le + lle);
  h << rhs, Eigen::Map<const Vec>(lr.h.data(), ll);
  he << rhs_eq, Eigen::Map<const Vec>(lr.h_eq.data(), lle);
  return solve_affine_vi_ipopt(M, F0, Gm, h, Ge, he, l, le, tol);
}

}  // namespace coevo::gne
