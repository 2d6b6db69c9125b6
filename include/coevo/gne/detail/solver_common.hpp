// Pieces shared by the GNE solvers: input checks, the starting point, the result epilogue.
#pragma once
#include <iostream>
#include <optional>
#include <sstream>

#include "coevo/core/errors.hpp"
#include "coevo/core/timer.hpp"
#include "coevo/gne/feasible_projection.hpp"
#include "coevo/gne/game.hpp"
#include "coevo/gne/residuals.hpp"
#include "coevo/gne/result.hpp"
#include "coevo/gne/settings.hpp"

namespace coevo::gne::detail {

/// Throws invalid_input unless the game's sizes are consistent and x, y0 fit.
template <Game G>
void check_game(const G& game, const Vec& x, const Vec* y0, const char* who) {
  const Index p = game.dimension(), n = game.state_dimension();
  std::ostringstream os;
  if (p < 1) os << who << ": the game has no decision variables";
  else if (x.size() != n) os << who << ": the state x must have size " << n << " (state_dimension), got " << x.size();
  else if (y0 && y0->size() != 0 && y0->size() != p) os << who << ": y0 must have size " << p << ", got " << y0->size();
  else if (game.local_set().dimension() != p)
    os << who << ": the local set has dimension " << game.local_set().dimension() << ", the game " << p;
  else if (!x.allFinite()) os << who << ": the state x must be finite";
  else if (y0 && y0->size() == p && !y0->allFinite()) os << who << ": y0 must be finite";
  else {
    Index s = 0;
    for (Index i = 0; i < game.num_agents(); ++i) {
      if (game.block_offset(i) != s) {
        os << who << ": agent " << i << " block offset " << game.block_offset(i) << " should be " << s;
        break;
      }
      s += game.block_size(i);
    }
    if (os.str().empty() && s != p) os << who << ": the block sizes sum to " << s << ", not p = " << p;
  }
  if (!os.str().empty()) throw invalid_input(os.str());
  game.shared_constraints().validate(p, n);
}

inline void check_settings(const Settings& s) {
  if (auto msg = s.validate()) throw invalid_input(*msg);
}

inline std::ostream& log_stream(const Settings& s) { return s.log ? *s.log : std::cout; }

/// The tolerance of the stopping test at the point y.
inline double tolerance(const Settings& s, const Vec& y) { return s.eps_abs + s.eps_rel * y.norm(); }

/// Constants of the game if it knows them.
template <Game G>
std::optional<MonotonicityConstants> constants_of(const G& game) {
  if constexpr (GameWithConstants<G>) return game.constants();
  else return std::nullopt;
}

/// Fills result.status/message for an infeasible K(x) found by the projector.
inline void report_infeasible(Result& r, const FeasibleSetProjector& proj) {
  r.status = Status::PrimalInfeasible;
  r.infeasible_constraints = proj.conflicting();
  std::string names;
  for (std::size_t k = 0; k < r.infeasible_constraints.size() && k < 8; ++k)
    names += (k ? "; " : "") + r.infeasible_constraints[k];
  if (r.infeasible_constraints.size() > 8) names += "; ...";
  r.message = "the feasible set K(x) is empty; inconsistent constraints: " + names;
}

/// Final natural and KKT residuals and the status from them. `converged_test` is the solver's own
/// stopping outcome; the status is downgraded honestly when the final check disagrees. `note`
/// (e.g. "F is not strongly monotone") ends the message whatever the outcome.
template <Game G>
void finish(const G& game, const Vec& x, FeasibleSetProjector& proj, const Settings& s, Result& r, bool stopped_ok,
            const std::string& why, const Timer& timer, const std::string& note = {}) {
  r.info.natural_residual = natural_residual(game, r.y, x, proj);
  if (r.multipliers.size() == 0) {
    // multipliers of the projection at the fixed point (step 1)
    r.multipliers = proj.lambda();
    r.multipliers_eq = proj.mu();
  }
  r.info.kkt_residual = kkt_residual(game, r.y, r.multipliers, r.multipliers_eq, x);
  const double tol = tolerance(s, r.y);
  const double nat = r.info.natural_residual;
  std::ostringstream os;
  if (stopped_ok && nat <= tol) {
    r.status = Status::Solved;
    os << "converged: natural residual " << nat << " <= " << tol;
  } else if (nat <= s.reduced_factor * tol) {
    r.status = Status::AlmostSolved;
    os << why << "; natural residual " << nat << " is within reduced_factor x tolerance";
  } else {
    if (r.status == Status::Unsolved || r.status == Status::Solved) r.status = Status::MaxIterations;
    os << why << "; natural residual " << nat << " > " << tol << " (not a solution)";
  }
  os << note;
  r.message = os.str();
  r.info.time_s = timer.seconds();
}

}  // namespace coevo::gne::detail
