#include <coevo/coevolution/coevolution.hpp>
#include <coevo/gne/extragradient.hpp>
#include <coevo/problem/all.hpp>
#include <iostream>
namespace cp = coevo::problem;
int main() {
  cp::Problem pb;  // x+ = A x + B u, u = omega (Kbar_1 y_1 + Kbar_2 y_2)   (eq:linear_dynamics)
  pb.A = coevo::Mat{{0.5, 0.1}, {0.1, 0.4}}.sparseView();
  pb.B = coevo::Mat{{1.0}, {0.5}}.sparseView();
  for (double target : {1.0, 2.0})  // J_i = 1/2 ||x+ - xbar_i||^2 + 1/2 y_i' R_i y_i
    pb.agents.push_back({.name = "agent", .Kbar = coevo::Mat::Identity(1, 1),
                         .Q = coevo::gne::Weight::scalar(1.0), .xbar = coevo::Vec::Constant(2, target),
                         .cost = cp::QuadraticCost{coevo::Mat::Identity(1, 1), coevo::Vec::Zero(1)},
                         .local = coevo::gne::BudgetSet{1, 3.0}, .polyhedron = {}});
  const auto lt = cp::to_light_touch(pb);                      // A, Bbar, theta_hat, eta(omega)
  const auto w = coevo::certificate::largest_omega(lt, 0.8);   // eq:LMI_test at rho = 0.8
  if (!w.certified) return 1;
  const auto r = coevo::coevolution::CoEvolution(cp::make_game(pb, w.omega),  // Algorithm 1
                                                 coevo::gne::SolodovTseng<coevo::gne::QuadraticGame>{})
                     .run(coevo::Vec::Zero(2));
  std::cout << "certified omega = " << w.omega << " at rho = " << w.rho << ", observed rate "
            << r.observed_rate << (r.observed_rate <= w.rho ? " <= rho" : " > rho") << ", def:e_GNEP residual "
            << r.equilibrium.residual << "\n";
  return r.converged ? 0 : 1;
}
