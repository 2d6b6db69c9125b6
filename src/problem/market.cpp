// The influencer market (paper sec:case_study) as a general Problem.
#include "coevo/problem/market.hpp"

#include <string>

namespace coevo::problem {

Problem from_market(const dynamics::MarketInstance& inst, const MarketOptions& options) {
  inst.validate();
  Problem pb;
  pb.name = "influencer market (N = " + std::to_string(inst.N) + ", m = " + std::to_string(inst.m) +
            ", n_F = " + std::to_string(inst.n_F) + ")";
  pb.A = inst.A_F;  // paper eq:LTI_network
  pb.B = inst.B_F;
  const Index m = inst.m;
  for (Index i = 0; i < inst.N; ++i) {
    Agent a;
    a.name = "firm " + std::to_string(i);
    a.Kbar = Mat::Identity(m, m);  // prop:controller-omega-BMI: K_i = omega I_m
    a.Q = gne::Weight::scalar(inst.q(i));
    a.xbar = inst.xbar.row(i).transpose();
    a.cost = QuadraticCost{inst.r(i) * Mat::Identity(m, m), {}};
    a.local = gne::BudgetSet{m, inst.budget(i)};
    pb.agents.push_back(std::move(a));
  }
  if (options.income_limits) {  // sum_i y_i^j <= iota^j
    std::vector<Triplet> t;
    for (Index i = 0; i < inst.N; ++i)
      for (Index j = 0; j < m; ++j) t.emplace_back(static_cast<int>(j), static_cast<int>(i * m + j), 1.0);
    SharedRows s;
    s.C.resize(m, inst.N * m);
    s.C.setFromTriplets(t.begin(), t.end());
    s.d = inst.iota;
    for (Index j = 0; j < m; ++j) s.names.push_back("income limit of influencer " + std::to_string(j));
    pb.shared.push_back(std::move(s));
  }
  if (options.state_bounds) pb.next_state_bounds = StateBounds{Vec::Zero(inst.n_F), inst.xmax};  // rem:state_constraints
  pb.x0 = Vec::Zero(inst.n_F);
  return pb;
}

}  // namespace coevo::problem
