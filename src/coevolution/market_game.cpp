// The influencer-market game (paper eq:single_prob_example_schematic).
#include "coevo/coevolution/market_game.hpp"

#include <cmath>
#include <sstream>

#include "coevo/core/errors.hpp"

namespace coevo::coevolution {

SpMat income_limit_rows(Index N, Index m) {
  std::vector<Triplet> t;
  for (Index i = 0; i < N; ++i)
    for (Index j = 0; j < m; ++j) t.emplace_back(static_cast<int>(j), static_cast<int>(i * m + j), 1.0);
  SpMat C(m, N * m);
  C.setFromTriplets(t.begin(), t.end());
  return C;
}

template <typename Real>
gne::BasicQuadraticGame<Real> make_market_game(const dynamics::MarketInstance& inst, double omega,
                                               const MarketGameOptions& options) {
  using Mat = MatX<Real>;
  if (!std::isfinite(omega) || omega < 0) {
    std::ostringstream os;
    os << "make_market_game: omega must be finite and >= 0, got " << omega;
    throw invalid_input(os.str());
  }
  inst.validate();
  gne::BasicQuadraticGame<Real> game(inst.A_F.template cast<Real>(), inst.B_F.template cast<Real>());  // eq:LTI_network
  const Index m = inst.m;
  for (Index i = 0; i < inst.N; ++i) {
    gne::BasicQuadraticAgent<Real> a;
    a.K = static_cast<Real>(omega) * Mat::Identity(m, m);  // paper prop:controller-omega-BMI: K_i = omega I_m
    a.Q = gne::BasicWeight<Real>::scalar(static_cast<Real>(inst.q(i)));
    a.xbar = inst.xbar.row(i).transpose().template cast<Real>();
    a.R = static_cast<Real>(inst.r(i)) * Mat::Identity(m, m);
    a.local = gne::BudgetSet{m, inst.budget(i)};
    a.name = "firm " + std::to_string(i);
    game.add_agent(std::move(a));
  }
  if (options.income_limits) {
    std::vector<std::string> names;
    for (Index j = 0; j < m; ++j) names.push_back("income limit of influencer " + std::to_string(j));
    game.add_shared_rows(income_limit_rows(inst.N, m), inst.iota, {}, std::move(names));
  }
  if (options.state_bounds) game.set_next_state_bounds(Vec::Zero(inst.n_F), inst.xmax);  // rem:state_constraints
  return game;
}

template gne::BasicQuadraticGame<double> make_market_game<double>(const dynamics::MarketInstance&, double,
                                                                  const MarketGameOptions&);
template gne::BasicQuadraticGame<long double> make_market_game<long double>(const dynamics::MarketInstance&, double,
                                                                            const MarketGameOptions&);

gne::QuadraticGame make_market_game(const dynamics::MarketInstance& inst, double omega,
                                    const MarketGameOptions& options) {
  return make_market_game<double>(inst, omega, options);
}

}  // namespace coevo::coevolution
