// Standing Assumption standing:basic (ii) at a state x: the feasible set K(x) = Omega(x) ∩ Y of
// paper eq:vGNE is nonempty and satisfies Slater's constraint qualification.
//
// For polyhedral K(x) = {y : C y <= d + E x, C_eq y = d_eq + E_eq x, y in Y} (Y polyhedral):
//  - nonempty: the exact projection of 0 onto K(x) succeeds (the in-house QP certifies
//    infeasibility otherwise and names the conflicting rows);
//  - Slater: K(x) still has a point after every inequality row a_k' y <= b_k is tightened to
//    a_k' y <= b_k - margin ||a_k||_2, i.e. K(x) contains a ball of radius `margin` within the
//    affine hull of the equalities (a strictly feasible point with geometric slack `margin`).
// Nonlinear shared constraints or non-polyhedral local sets (Ball, ConvexSet) are not checked.
//
//   const auto c = coevo::gne::check_feasible_set(game, x);
//   if (c.verdict != coevo::gne::FeasibleSetCheck::Verdict::Slater) std::cout << c.message;
//   coevo::gne::require_standing_basic(game, x);   // throws coevo::invalid_input instead
#pragma once
#include <string>
#include <vector>

#include "coevo/core/types.hpp"
#include "coevo/gne/game.hpp"
#include "coevo/gne/sets.hpp"

namespace coevo::gne {

struct FeasibleSetCheck {
  enum class Verdict {
    Slater,      ///< nonempty with a strictly feasible point (slack >= margin)
    NoInterior,  ///< nonempty, but no point with slack `margin`: Slater fails (numerically)
    Empty,       ///< K(x) is empty (certified by the projection QP)
    NotChecked,  ///< nonlinear shared constraints or a non-polyhedral local set
  };
  Verdict verdict = Verdict::NotChecked;
  double margin = 0.0;
  std::vector<std::string> conflicting;  ///< rows found inconsistent (Empty / NoInterior)
  std::string message;                   ///< one line
};

[[nodiscard]] const char* to_string(FeasibleSetCheck::Verdict v) noexcept;

/// Checks standing:basic (ii) for K(x) = {y in Y : C y <= d + E x, C_eq y = d_eq + E_eq x}.
/// Throws invalid_input on inconsistent sizes or margin not finite and > 0.
[[nodiscard]] FeasibleSetCheck check_feasible_set(const ProductSet& Y, const SharedConstraints& S,
                                                  const Vec& x, double margin = 1e-7);

template <Game G>
[[nodiscard]] FeasibleSetCheck check_feasible_set(const G& game, const Vec& x, double margin = 1e-7) {
  return check_feasible_set(game.local_set(), game.shared_constraints(), x, margin);
}

/// Throws coevo::invalid_input("K(x) = Omega(x) ∩ Y: expected nonempty with a Slater point
/// (standing:basic (ii)), found ...") when the check says Empty or NoInterior.
void require_standing_basic(const ProductSet& Y, const SharedConstraints& S, const Vec& x, double margin = 1e-7);

/// The same for a game (its sets are double data; x is rounded to double for the check).
template <Game G>
void require_standing_basic(const G& game, const VecX<scalar_t<G>>& x, double margin = 1e-7) {
  require_standing_basic(game.local_set(), game.shared_constraints(), Vec(x.template cast<double>()), margin);
}

}  // namespace coevo::gne
