// The GNE solvers on random strongly monotone affine games with polyhedral shared constraints,
// against two independent references:
//   - the VI's KKT system solved as one convex QP by Ipopt (gne/vgne_ipopt.hpp: interior point,
//     no projection, no fixed-point iteration);
//   - for potential games (symmetric M), the QP min 1/2 y'My + q'y over K solved by Ipopt directly
//     in this file.
// Plus the variational property (one multiplier for all agents; no best response improves by more
// than 1e-9 relative) and bad input.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <random>

#include "coevo/core/errors.hpp"
#include "coevo/gne/gne.hpp"
#include "coevo/gne/vgne_ipopt.hpp"
#include "coevo/nlp/ipopt.hpp"

using namespace coevo;
using namespace coevo::gne;

namespace {

struct RandomGame {
  AffineGame game;
  Vec x;
};

// M = S + W: S symmetric positive definite (eta >= 0.2), W skew with zero diagonal blocks (so that
// every agent has a cost). Local sets: boxes or budget sets. Shared rows C y <= d + E x built so that
// y_feas (inside the local sets) satisfies them strictly; q pulls the solution outside so that some
// shared rows bind.
RandomGame make_random_game(unsigned seed, bool potential) {
  std::mt19937 g(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Index N = 2 + seed % 3;
  std::vector<Index> sizes;
  for (Index i = 0; i < N; ++i) sizes.push_back(1 + static_cast<Index>((seed + i) % 3));
  Index p = 0;
  for (Index s : sizes) p += s;
  Mat Rm = Mat::NullaryExpr(p, p, [&]() { return 2 * u(g) - 1; });
  Mat M = Rm * Rm.transpose() / static_cast<double>(p) + 0.2 * Mat::Identity(p, p);
  if (!potential) {
    Mat W = Mat::NullaryExpr(p, p, [&]() { return 2 * u(g) - 1; });
    W = W - Mat(W.transpose());
    Index o = 0;
    for (Index s : sizes) {
      W.block(o, o, s, s).setZero();
      o += s;
    }
    M += W;
  }
  const Index n = 2;
  Mat EF = Mat::NullaryExpr(p, n, [&]() { return u(g) - 0.5; });
  const Vec q = Vec::NullaryExpr(p, [&]() { return -3.0 * u(g) - 1.0; });  // pushes y up
  AffineGame game(M, q, sizes, EF);
  ProductSet Y;
  Vec y_feas(p);
  Index o = 0;
  for (Index i = 0; i < N; ++i) {
    const Index s = sizes[static_cast<std::size_t>(i)];
    if (i % 2 == 0) {
      Y.add(Box{Vec::Constant(s, -1.0), Vec::Constant(s, 2.0)}, "agent " + std::to_string(i));
      y_feas.segment(o, s).setConstant(0.1);
    } else {
      Y.add(BudgetSet{s, 1.5}, "agent " + std::to_string(i));
      y_feas.segment(o, s).setConstant(0.1);
    }
    o += s;
  }
  game.set_local_set(Y);
  const Index l = 1 + seed % 3;
  Mat C = Mat::NullaryExpr(l, p, [&]() { return u(g); });  // nonnegative rows: y pushed up binds them
  Mat E = Mat::NullaryExpr(l, n, [&]() { return 0.2 * (u(g) - 0.5); });
  const Vec x = Vec::NullaryExpr(n, [&]() { return u(g); });
  Vec d = C * y_feas - E * x + Vec::Constant(l, 0.3);
  auto& S = game.shared();
  S.C = C.sparseView();
  S.d = d;
  S.E = E.sparseView();
  return {game, x};
}

Settings tight() {
  Settings s;
  s.eps_abs = 1e-11;
  return s;
}

// Potential-game reference: min 1/2 y'My + q'y + y'E x over K (M symmetric), by Ipopt.
Vec potential_reference(const AffineGame& game, const Vec& x) {
  const Index p = game.dimension();
  LinearRows lr;
  game.local_set().append_rows(lr);
  const auto& S = game.shared_constraints();
  const Index l = S.rows(), ll = static_cast<Index>(lr.h.size());
  Mat G = Mat::Zero(l + ll, p);
  G.topRows(l) = Mat(S.C);
  for (const auto& t : lr.G) G(l + t.row(), t.col()) += t.value();
  Vec rhs;
  S.rhs(x, rhs);
  Vec h(l + ll);
  h << rhs, Eigen::Map<const Vec>(lr.h.data(), ll);
  Vec lin;
  game.pseudo_gradient(Vec::Zero(p), x, lin);  // q + E x
  const Mat M = game.M();
  nlp::Problem P;
  P.x_lower = Vec::Constant(p, -nlp::infinity);
  P.x_upper = Vec::Constant(p, nlp::infinity);
  P.g_lower = Vec::Constant(l + ll, -nlp::infinity);
  P.g_upper = h;
  P.objective = [&](const Vec& y) { return 0.5 * y.dot(M * y) + lin.dot(y); };
  P.gradient = [&](const Vec& y, Vec& gr) { gr = M * y + lin; };
  P.constraints = [&](const Vec& y, Vec& c) { c = G * y; };
  P.jacobian = [&](const Vec&, Mat& J) { J = G; };
  P.hessian = [&](const Vec&, double s, const Vec&, Mat& H) { H = s * M; };
  nlp::Settings ns;
  ns.tol = 1e-13;
  const auto r = nlp::solve(P, Vec::Zero(p), ns);
  EXPECT_TRUE(is_usable(r.status)) << r.message;
  // Ipopt relaxes bounds by 1e-8: solve the equality-constrained QP on its active set exactly and
  // keep it if it is optimal (feasible, multipliers >= 0)
  std::vector<Index> A;
  for (Index k = 0; k < G.rows(); ++k)
    if (r.lambda(k) > std::abs(h(k) - G.row(k).dot(r.x))) A.push_back(k);
  const Index na = static_cast<Index>(A.size());
  Mat K = Mat::Zero(p + na, p + na);
  Vec b(p + na);
  K.topLeftCorner(p, p) = M;
  b.head(p) = -lin;
  for (Index a = 0; a < na; ++a) {
    K.block(0, p + a, p, 1) = G.row(A[static_cast<std::size_t>(a)]).transpose();
    K.block(p + a, 0, 1, p) = G.row(A[static_cast<std::size_t>(a)]);
    b(p + a) = h(A[static_cast<std::size_t>(a)]);
  }
  const Vec sol = K.fullPivLu().solve(b);
  EXPECT_GE(na == 0 ? 0.0 : sol.tail(na).minCoeff(), 0.0);
  EXPECT_LE((G * sol.head(p) - h).maxCoeff(), 1e-12);
  return sol.head(p);
}

template <typename Solver>
Result run(const AffineGame& game, const Vec& x) {
  Solver s(tight());
  return s.solve(game, x);
}

}  // namespace

class GneRandomAffine : public ::testing::TestWithParam<unsigned> {};

TEST_P(GneRandomAffine, AllSolversAgreeWithIpoptKkt) {
  const auto [game, x] = make_random_game(GetParam(), false);
  ASSERT_GT(game.constants().eta, 0.0);
  const VgneKktResult ref = solve_vgne_kkt_ipopt(game, x, 1e-13);
  ASSERT_TRUE(is_usable(ref.status)) << ref.message;
  ASSERT_GT(ref.lambda_shared.maxCoeff(), 1e-6) << "the test wants an active shared constraint";
  const Result results[] = {run<Extragradient<AffineGame>>(game, x), run<SolodovTseng<AffineGame>>(game, x),
                            run<ForwardBackward<AffineGame>>(game, x)};
  const char* names[] = {"extragradient", "solodov-tseng", "pfb"};
  for (int k = 0; k < 3; ++k) {
    const Result& r = results[k];
    ASSERT_EQ(r.status, Status::Solved) << names[k] << ": " << r.message;
    EXPECT_LE((r.y - ref.y).cwiseAbs().maxCoeff(), 1e-8) << names[k];
    EXPECT_LE((r.multipliers - ref.lambda_shared).cwiseAbs().maxCoeff(), 1e-6) << names[k];
    EXPECT_LE(r.info.kkt_residual, 1e-9) << names[k];
  }
}

TEST_P(GneRandomAffine, PotentialGameMatchesQp) {
  const auto [game, x] = make_random_game(GetParam() + 100, true);
  const Vec yref = potential_reference(game, x);
  for (const Result& r : {run<Extragradient<AffineGame>>(game, x), run<SolodovTseng<AffineGame>>(game, x),
                          run<ForwardBackward<AffineGame>>(game, x)}) {
    ASSERT_EQ(r.status, Status::Solved) << r.message;
    EXPECT_LE((r.y - yref).cwiseAbs().maxCoeff(), 1e-8);
  }
}

TEST_P(GneRandomAffine, VariationalProperty) {
  const auto [game, x] = make_random_game(GetParam() + 200, false);
  const Result r = run<ForwardBackward<AffineGame>>(game, x);
  ASSERT_EQ(r.status, Status::Solved) << r.message;
  // one multiplier vector: every agent's own KKT conditions hold with the SAME lambda
  const auto& S = game.shared_constraints();
  Vec F;
  game.pseudo_gradient(r.y, x, F);
  const Vec g = F + S.C.transpose() * r.multipliers;
  for (Index i = 0; i < game.num_agents(); ++i) {
    const Index o = game.block_offset(i), s = game.block_size(i);
    Vec z(game.dimension());
    game.local_set().project(r.y - g, z);
    EXPECT_LE((r.y.segment(o, s) - z.segment(o, s)).norm(), 1e-9) << "agent " << i;
  }
  EXPECT_GE(r.multipliers.minCoeff(), 0.0);
  // no unilateral deviation helps (independent: each agent's QP, not the VI)
  const BestResponseReport br = best_response_check(game, r.y, x);
  ASSERT_EQ(br.status, Status::Solved) << br.message;
  EXPECT_TRUE(br.used_qp);
  EXPECT_LE(br.max_relative_decrease, 1e-9);
  // a BR can be "worse" than y only by the rounding of the cost evaluations (J_i = O(10))
  EXPECT_GE(br.max_relative_decrease, -1e-10);
  // and a perturbed, non-equilibrium point is detected
  Vec yb = r.y;
  yb(0) -= 0.3;
  game.local_set().project(Vec(yb), yb);
  const BestResponseReport bad = best_response_check(game, yb, x);
  EXPECT_GT(bad.max_decrease, 1e-4);
}

INSTANTIATE_TEST_SUITE_P(Seeds, GneRandomAffine, ::testing::Range(1u, 9u));

TEST(GneSolvers, EmptyFeasibleSetIsReportedWithNames) {
  AffineGame game(Mat::Identity(2, 2), Vec::Zero(2), {1, 1});
  ProductSet Y;
  Y.add(Box{Vec::Zero(1), Vec::Ones(1)}, "agent 0");
  Y.add(Box{Vec::Zero(1), Vec::Ones(1)}, "agent 1");
  game.set_local_set(Y);
  game.shared().C = (Mat(1, 2) << -1, -1).finished().sparseView();  // y0 + y1 >= 3: impossible in the box
  game.shared().d = Vec::Constant(1, -3.0);
  game.shared().names = {"demand y0 + y1 >= 3"};
  // independent answer: on the box y0 + y1 <= 2 < 3, so K is empty; every solver (pFB too, which
  // never projects onto K while it iterates) must say so and name the row
  for (int k = 0; k < 3; ++k) {
    const Result r = solve(game, Vec(0), static_cast<Method>(k));
    SCOPED_TRACE(std::string(to_string(static_cast<Method>(k))) + ": " + r.message);
    EXPECT_EQ(r.status, Status::PrimalInfeasible);
    ASSERT_FALSE(r.infeasible_constraints.empty());
    EXPECT_NE(r.message.find("demand y0 + y1 >= 3"), std::string::npos);
    EXPECT_LE(r.info.iterations, 1);
  }
}

TEST(GneSolvers, NotStronglyMonotoneIsSaidHonestly) {
  // F(y) = (y1, -y0) on [-1, 1]^2: monotone, eta = 0; projected (pFB without shared rows:
  // projected gradient) iterations cycle, extragradient converges.
  Mat M(2, 2);
  M << 0, 1, -1, 0;
  AffineGame game(M, Vec::Zero(2), {1, 1});
  ProductSet Y;
  Y.add(Box{-Vec::Ones(1), Vec::Ones(1)});
  Y.add(Box{-Vec::Ones(1), Vec::Ones(1)});
  game.set_local_set(Y);
  EXPECT_EQ(game.constants().eta, 0.0);
  Settings s;
  s.max_iter = 3000;
  ForwardBackward<AffineGame> fb(s);
  const Result& r = fb.solve(game, Vec(0), (Vec(2) << 0.5, 0.5).finished());
  EXPECT_FALSE(is_usable(r.status)) << r.message;
  EXPECT_NE(r.message.find("not strongly monotone"), std::string::npos) << r.message;
  Extragradient<AffineGame> eg(s);
  const Result& re = eg.solve(game, Vec(0), (Vec(2) << 0.5, 0.5).finished());
  EXPECT_EQ(re.status, Status::Solved) << re.message;
  EXPECT_LE(re.y.norm(), 1e-8);
}

TEST(GneSolvers, BadInputThrows) {
  AffineGame game(Mat::Identity(2, 2), Vec::Zero(2), {1, 1});
  Extragradient<AffineGame> eg;
  EXPECT_THROW(eg.solve(game, Vec(0), Vec::Zero(3)), invalid_input);   // y0 size
  EXPECT_THROW(eg.solve(game, Vec::Zero(1)), invalid_input);           // x size
  game.shared().C = SpMat(1, 3);                                       // C has the wrong width
  game.shared().d = Vec::Zero(1);
  EXPECT_THROW(eg.solve(game, Vec(0)), invalid_input);
  Settings bad;
  bad.armijo_nu = 1.5;
  EXPECT_TRUE(bad.validate().has_value());
  EXPECT_NE(bad.validate()->find("armijo_nu"), std::string::npos);
  EXPECT_THROW(AffineGame(Mat::Identity(2, 2), Vec::Zero(2), {1, 2}), invalid_input);
  EXPECT_THROW(AffineGame(Mat::Identity(2, 2), Vec::Zero(3), {1, 1}), invalid_input);
}

TEST(GneSolvers, CallbackSeesIterationsAndCanStop) {
  const auto [game, x] = make_random_game(3, false);
  Settings s = tight();
  int calls = 0;
  s.callback = [&](const IterationInfo& info) {
    ++calls;
    EXPECT_NE(info.y, nullptr);
    return info.iteration < 2;
  };
  SolodovTseng<AffineGame> st(s);
  const Result& r = st.solve(game, x);
  EXPECT_EQ(calls, 3);
  EXPECT_EQ(r.status, coevo::Status::Interrupted);
  EXPECT_NE(r.message.find("callback"), std::string::npos);
  EXPECT_EQ(r.info.iterations, 2);
  // the residual at the returned point is still reported, and recomputes independently
  EXPECT_NEAR(r.info.natural_residual, natural_residual(game, r.y, x), 1e-12);
}

TEST(GneSolvers, ForwardBackwardCallbackStopsWithInterrupted) {
  const auto [game, x] = make_random_game(3, true);
  Settings s = tight();
  int calls = 0;
  s.callback = [&](const IterationInfo& info) {
    ++calls;
    EXPECT_NE(info.multipliers, nullptr);
    return info.iteration < 4;
  };
  ForwardBackward<AffineGame> fb(s);
  const Result& r = fb.solve(game, x);
  EXPECT_EQ(calls, 5);
  EXPECT_EQ(r.status, coevo::Status::Interrupted);
  EXPECT_FALSE(coevo::is_usable(r.status));
  // without the callback the same solve runs to convergence
  ForwardBackward<AffineGame> plain(tight());
  EXPECT_TRUE(coevo::is_usable(plain.solve(game, x).status));
}
