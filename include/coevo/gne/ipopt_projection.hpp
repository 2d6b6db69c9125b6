// Projection onto K(x) = Y ∩ Omega(x) for general convex sets, as the NLP
//   min 1/2 ||y - z||^2  s.t.  y in Y (boxes as bounds, balls and ConvexSets as g(y) <= 0,
//   polyhedral blocks as rows),  C y <= d + E x,  C_eq y = d_eq + E_eq x,  g_k(y, x) <= 0,
// solved by Ipopt (coevo::nlp::solve). Dense derivatives: meant for up to a few hundred variables. Double only.
#pragma once
#include <string>

#include "coevo/core/status.hpp"
#include "coevo/core/types.hpp"
#include "coevo/gne/game.hpp"
#include "coevo/gne/sets.hpp"

namespace coevo::gne {

struct IpoptProjection {
  Status status = Status::Unsolved;
  std::string message;
  Vec y;
  Vec lambda;     ///< shared linear inequality multipliers (>= 0)
  Vec mu;         ///< shared equality multipliers
  Vec lambda_nl;  ///< shared nonlinear multipliers (>= 0)
  int iterations = 0;
};

/// Throws backend_unavailable when libcoevo was built without Ipopt.
IpoptProjection project_with_ipopt(const ProductSet& Y, const SharedConstraints& S, const Vec& x, const Vec& z,
                                   double tol = 1e-12);

}  // namespace coevo::gne
