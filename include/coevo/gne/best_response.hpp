// The best-response check (double games): the user-facing evidence that y is a GNE (paper eq:standard_GNE).
// For each agent i, with the others fixed at y_{-i},
//   BR_i = argmin { J_i(w, y_{-i}, x) : w in Y_i, (w, y_{-i}) in Omega(x) },
//   decrease_i = J_i(y) - J_i(BR_i, y_{-i}) >= 0,
// and y is a GNE iff every decrease is zero. Quadratic games (QuadraticCosts: constant Hessian H_i)
// with polyhedral Y_i and linear shared constraints use the in-house QP, exact to rounding:
//   min_d F_i(y)'d + 1/2 d'H_i d,  d = w - y_i,  via v = L'd (H_i = L L'), i.e. the projection of
//   -L^{-1} F_i onto {G L^{-T} v <= h - G y_i}  (gne/polyhedral_projection.hpp).
// Other games use Ipopt on the agent's NLP, with the gradient F_i((w, y_{-i}), x).
#pragma once
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "coevo/core/errors.hpp"
#include "coevo/core/status.hpp"
#include "coevo/gne/game.hpp"

namespace coevo::gne {

struct BestResponseReport {
  Status status = Status::Unsolved;  ///< Solved when every agent's problem was solved
  std::string message;
  Vec best_response;                 ///< stacked BR_i (size p)
  std::vector<double> cost;          ///< J_i(y, x)
  std::vector<double> best_cost;     ///< J_i(BR_i, y_{-i}, x)
  std::vector<double> decrease;      ///< cost - best_cost (>= 0 up to rounding)
  double max_decrease = 0.0;
  double max_relative_decrease = 0.0;  ///< max_i decrease_i / max(1, |J_i(y)|)
  Index worst_agent = -1;
  bool used_qp = false;  ///< true when every agent went through the in-house QP
};

/// The agent's problem in a form the solvers below take (filled by the template).
struct AgentProblem {
  Index offset = 0, size = 0;
  Vec y;               ///< the full candidate
  Vec grad;            ///< F_i(y, x)
  Mat hessian;         ///< H_i (QP route only)
  double cost = 0.0;   ///< J_i(y, x)
  // constraints on w (agent variables only): G w <= h, G_eq w = h_eq (local polyhedral + shared rows)
  Mat G, G_eq;
  Vec h, h_eq;
  std::vector<Set> local;  ///< the local blocks of the agent (for the Ipopt route)
  std::vector<Index> local_offsets;  ///< offsets of the local blocks inside the agent's vector
  std::function<double(const Vec& w)> objective;          ///< Ipopt route
  std::function<void(const Vec& w, Vec& g)> gradient;     ///< Ipopt route
  std::vector<std::function<double(const Vec& w)>> nl;    ///< shared nonlinear g(w) <= 0
  std::vector<std::function<void(const Vec& w, Vec& g)>> nl_grad;
};

struct AgentBestResponse {
  Status status = Status::Unsolved;
  std::string message;
  Vec w;
  double best_cost = 0.0;
};

/// In-house QP route (polyhedral local set, linear shared rows, constant Hessian).
AgentBestResponse best_response_qp(const AgentProblem& prob);
/// Ipopt route (any convex local set; nonlinear shared constraints). Throws backend_unavailable
/// without Ipopt.
AgentBestResponse best_response_ipopt(const AgentProblem& prob, double tol = 1e-12);

/// Best responses of every agent to y at the state x.
template <GameWithCosts G>
BestResponseReport best_response_check(const G& game, const Vec& y, const Vec& x);

}  // namespace coevo::gne

#include "coevo/gne/detail/best_response_impl.hpp"
