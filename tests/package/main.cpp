// Consumer of the installed package (ctest `package.consumer`, tests/package/run.cmake): a user's
// program built only against the installed headers, library and CMake config. It uses the public
// API end to end and checks every outcome against something computed here with Eigen:
//   1. an SDP solve (min x s.t. x I - F0 ⪰ 0: the optimum is lambda_max(F0));
//   2. a generated influencer-market instance (A_F Schur, B_F = tau W_FI, eq:LTI_network);
//   3. a certified light-touch design (eq:LMI_test) and its independent check;
//   4. a GNE solve of the market game (feasible, and the variational inequality at feasible points);
//   5. a short co-evolution simulation (Algorithm alg:two_layer: x_{k+1} = A x_k + B u_k step by step,
//      the final equilibrium, the observed rate against the certified rho).
// Exit code 0 only when every check holds; each failure is printed.
#include <coevo/coevo.hpp>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <iostream>
#include <string>

namespace {

int failures = 0;

void check(bool ok, const std::string& what) {
  std::cout << (ok ? "  ok    " : "  FAIL  ") << what << std::endl;  // flushed: a crash keeps the log
  if (!ok) ++failures;
}

double lambda_max_sym(const coevo::Mat& M) {
  return Eigen::SelfAdjointEigenSolver<coevo::Mat>(0.5 * (M + M.transpose()), Eigen::EigenvaluesOnly)
      .eigenvalues()
      .maxCoeff();
}

void sdp_solve() {
  std::cout << "sdp\n";
  coevo::Mat F0(3, 3);
  F0 << 1.0, 0.5, -0.2, 0.5, -0.3, 0.7, -0.2, 0.7, 0.4;
  coevo::sdp::Problem p;
  const auto b = p.add_block(coevo::sdp::BlockKind::Dense, 3);
  const auto x = p.add_variable(1.0);
  for (coevo::Index i = 0; i < 3; ++i) {
    p.add_entry(x, b, i, i, 1.0);
    for (coevo::Index j = i; j < 3; ++j) p.add_entry(0, b, i, j, F0(i, j));
  }
  p.validate();
  coevo::sdp::Settings s;
  s.verbose = false;
  const auto r = coevo::sdp::solve(p, s);
  check(r.status == coevo::Status::Solved, std::string("status ") + std::string(coevo::to_string(r.status)));
  const double want = lambda_max_sym(F0);
  check(std::abs(r.info.primal_objective - want) <= 1e-7 * (1.0 + std::abs(want)),
        "optimum = lambda_max(F0) = " + std::to_string(want) + ", got " + std::to_string(r.info.primal_objective));
}

}  // namespace

int main() {
  std::cout << coevo::build_info();
  namespace cert = coevo::certificate;
  namespace co = coevo::coevolution;
  namespace dyn = coevo::dynamics;
  namespace gne = coevo::gne;
  using coevo::Mat;
  using coevo::Vec;

  sdp_solve();

  std::cout << "market instance\n";
  dyn::MarketSettings ms;
  ms.N = 3;
  ms.m = 2;
  ms.n_F = 20;
  ms.num_edges = 40;
  const auto inst = dyn::generate_market(ms);
  const Mat A = inst.A_F_dense(), B = inst.B_F_dense();
  const double sr = Eigen::SelfAdjointEigenSolver<Mat>(A, Eigen::EigenvaluesOnly).eigenvalues().cwiseAbs().maxCoeff();
  check(inst.N == 3 && inst.m == 2 && inst.n_F == 20 && inst.num_edges() == 40, "sizes as asked");
  check(sr < 1.0, "A_F is Schur (spectral radius " + std::to_string(sr) + ")");
  check((B - inst.tau * inst.W_FI_dense()).cwiseAbs().maxCoeff() <= 1e-14, "B_F = tau W_FI");
  check(std::abs(dyn::spectral_radius(inst.A_F) - sr) <= 1e-10, "dynamics::spectral_radius = dense value");

  std::cout << "certified design\n";
  const auto lt = cert::LightTouchProblem::from(inst);
  const double rho = sr + 0.5 * (1.0 - sr);
  const auto w = cert::largest_omega(lt, rho);
  check(w.certified && w.omega > 0.0 && w.omega <= 1.0, "largest_omega certified omega = " + std::to_string(w.omega));
  check(w.certificate.verified, "certificate verified: " + w.certificate.message);
  const auto printed = cert::check_lmi_test(lt, w.omega, rho, w.certificate.X, w.certificate.lambda);
  check(printed.holds && printed.lambda_max < 0.0 && printed.lambda_min_X > 0.0, "eq:LMI_test as printed holds");
  const double omega = w.certified ? w.omega : 0.5;

  std::cout << "gne solve\n";
  const auto game = co::make_market_game(inst, omega);
  gne::Settings gs;
  gs.eps_abs = 1e-11;
  gne::SolodovTseng<gne::QuadraticGame> solver(gs);
  const Vec x0 = Vec::Zero(inst.n_F);
  const auto& g = solver.solve(game, x0);
  check(g.status == coevo::Status::Solved, "status " + std::string(coevo::to_string(g.status)) + ": " + g.message);
  const Vec y = g.y;
  check(y.size() == inst.N * inst.m && y.minCoeff() >= -1e-12, "y >= 0");
  bool budgets = true;
  for (coevo::Index i = 0; i < inst.N; ++i) budgets = budgets && y.segment(i * inst.m, inst.m).sum() <= inst.budget(i) + 1e-9;
  check(budgets, "1'y_i <= budget_i");
  // At x = 0, z = 0 and z = y / 2 are feasible (B_F >= 0, so 0 <= B_F u <= xmax): the variational
  // inequality F(y)'(z - y) >= 0 of eq:vGNE gives F(y)'y <= 0 up to the tolerance.
  Vec F;
  game.pseudo_gradient(y, x0, F);
  check(F.dot(y) <= 1e-8 * (1.0 + F.norm() * y.norm()), "F(y)'(0 - y) >= 0 (eq:vGNE at a feasible point)");

  std::cout << "co-evolution\n";
  co::Settings cs;
  cs.eps = 1e-10;
  cs.max_iter = 2000;
  gne::SolodovTseng<gne::QuadraticGame> loop_solver(gs);
  co::CoEvolution loop(game, loop_solver, cs);  // run() returns a reference into the loop object
  const auto& r = loop.run(0.5 * inst.xmax);  // inside the state bounds
  check(r.converged, "converged in " + std::to_string(r.steps) + " steps: " + r.message);
  double worst_step = 0.0;
  for (std::size_t k = 0; k + 1 < r.trajectory.size(); ++k) {
    const auto& rec = r.trajectory[k];
    Vec u = Vec::Zero(inst.m);
    for (coevo::Index i = 0; i < inst.N; ++i) u += omega * rec.y.segment(i * inst.m, inst.m);
    const Vec next = A * rec.x + B * u;  // eq:LTI_network with u = omega sum_i y_i
    worst_step = std::max(worst_step, (r.trajectory[k + 1].x - next).norm() / (1.0 + next.norm()));
  }
  check(r.trajectory.size() > 2 && worst_step <= 1e-12, "x_{k+1} = A x_k + B u_k at every step");
  check(r.equilibrium.done && r.equilibrium.residual <= 1e-8, "Definition def:e_GNEP at x*");
  const Vec xs = (Mat::Identity(inst.n_F, inst.n_F) - A).partialPivLu().solve(B * game.input(r.y_final));
  check((xs - r.equilibrium.x_star).norm() <= 1e-9 * (1.0 + xs.norm()), "x* = (I - A)^{-1} B u*");
  if (!r.state_constraint_active) {
    check(r.observed_rate <= rho + 1e-6, "observed rate " + std::to_string(r.observed_rate) + " <= certified rho " +
                                             std::to_string(rho));
  } else {
    std::cout << "  skip  observed rate: a state bound was active (no certificate covers the run)" << std::endl;
  }

  std::cout << (failures == 0 ? "consumer: ok\n" : "consumer: " + std::to_string(failures) + " check(s) failed\n");
  return failures == 0 ? 0 : 1;
}
