// Every published problem of ../shared/gnep/, read through the gnep-anchor/1 reader, solved by
// every solver that applies, against the file's independent high-accuracy `computed.x` and its
// stated tolerances (`tolerance.x_abs`, `tolerance.residual`). The files are read in place.
// pFB applies when its step sizes have a theory: F affine (exact eta, ell from F_affine) and
// strongly monotone (eta > 0). Published non-variational GNEs must not be returned.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "coevo/gne/best_response.hpp"
#include "coevo/gne/file_game.hpp"
#include "coevo/gne/residuals.hpp"
#include "coevo/gne/solve.hpp"
#include "shared_data.hpp"

using namespace coevo;
using namespace coevo::gne;

namespace {

std::vector<std::string> problem_files() {
  std::vector<std::string> out;
  const auto dir = coevo::test::shared_path("gnep");
  if (dir.empty()) return {"<absent>"};
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().extension() == ".json") out.push_back(e.path().stem().string());
  std::sort(out.begin(), out.end());
  return out;
}

struct Case {
  std::string file;
  Method method;
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.file << " / " << to_string(c.method); }

std::vector<Case> cases() {
  std::vector<Case> c;
  for (const auto& f : problem_files())
    for (Method m : {Method::Extragradient, Method::SolodovTseng, Method::ForwardBackward}) c.push_back({f, m});
  return c;
}

}  // namespace

class GnepFile : public ::testing::TestWithParam<Case> {};

TEST_P(GnepFile, ReproducesComputedSolution) {
  COEVO_REQUIRE_SHARED("gnep");
  const auto& [name, method] = GetParam();
  const FileProblem prob = read_gnep_file(coevo::test::shared_path("gnep") / (name + ".json"));
  if (!prob.variational_reformulation()) GTEST_SKIP() << "gnep_player_convex: no variational reformulation";
  const FileGame& game = *prob.game;
  if (method == Method::ForwardBackward && !(game.is_affine() && game.constants().eta > 0))
    GTEST_SKIP() << "pFB needs exact constants with eta > 0 (F affine and strongly monotone); "
                 << name << (game.is_affine() ? " has eta = " + std::to_string(game.constants().eta) : " has a non-affine F");
  ASSERT_TRUE(prob.computed_x.has_value());
  Settings s;
  s.eps_abs = 0.1 * prob.tol_residual;
  s.max_iter = 200000;
  Vec y0(game.dimension());
  game.local_set().project(Vec::Ones(game.dimension()), y0);
  const Result r = solve(game, Vec(), method, s, y0);
  ASSERT_EQ(r.status, Status::Solved) << name << " / " << to_string(method) << ": " << r.message;
  // independent checks: residual recomputed from the input data, distance to the file's solution
  const double nat = natural_residual(game, r.y, Vec());
  EXPECT_LE(nat, prob.tol_residual);
  EXPECT_LE((r.y - *prob.computed_x).cwiseAbs().maxCoeff(), prob.tol_x_abs) << name << " / " << to_string(method);
  // never a published non-variational GNE
  for (const auto& ref : prob.references)
    if (ref.variational == "false" && ref.x.size() == r.y.size()) {
      EXPECT_GT((r.y - ref.x).cwiseAbs().maxCoeff(), 1e-3) << "returned the non-variational point " << ref.label;
      EXPECT_GT(natural_residual(game, ref.x, Vec()), 1e-3) << ref.label << " should not pass as a v-GNE";
    }
  // equilibrium evidence for games with quadratic costs (exact in-house QP best responses)
  if (game.quadratic_costs()) {
    const BestResponseReport br = best_response_check(game, r.y, Vec());
    ASSERT_EQ(br.status, Status::Solved) << br.message;
    EXPECT_TRUE(br.used_qp);
    EXPECT_LE(br.max_relative_decrease, 1e-9) << br.message;
  }
}

INSTANTIATE_TEST_SUITE_P(Shared, GnepFile, ::testing::ValuesIn(cases()), [](const auto& info) {
  std::string n = info.param.file + "_" + std::string(to_string(info.param.method));
  for (auto& ch : n)
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  return n;
});

TEST(GnepReader, RejectsMalformedFiles) {
  const auto dir = std::filesystem::temp_directory_path() / "coevo_gnep_reader_test";
  std::filesystem::create_directories(dir);
  auto write = [&](const std::string& name, const std::string& text) {
    const auto p = dir / name;
    std::ofstream(p) << text;
    return p;
  };
  EXPECT_THROW(read_gnep_file(dir / "does_not_exist.json"), parse_error);
  EXPECT_THROW(read_gnep_file(write("bad.json", "{ not json")), parse_error);
  const std::string ok_head = R"J({"schema": "gnep-anchor/1", "class": "nep", "n": 2,
    "players": [{"name": "a", "vars": [0]}, {"name": "b", "vars": [1]}],)J";
  // F with the wrong length (dimension mismatch)
  EXPECT_THROW(read_gnep_file(write("f.json", ok_head + R"J("cost": ["x[0]^2", "x[1]^2"], "F": ["2*x[0]"]})J")), parse_error);
  // unknown name in an expression
  EXPECT_THROW(read_gnep_file(write("g.json", ok_head + R"J("cost": ["x[0]^2", "x[1]^2"], "F": ["2*x[0]*zz", "2*x[1]"]})J")),
               parse_error);
  // empty bounds
  EXPECT_THROW(read_gnep_file(write("h.json", ok_head + R"J("cost": ["x[0]^2", "x[1]^2"], "F": ["2*x[0]", "2*x[1]"],
      "bounds": {"lower": [1, 0], "upper": [0, 1]}})J")), parse_error);
  // a valid file: F evaluated by muparser agrees with the closed form
  const auto p = write("ok.json", ok_head + R"J("params": {"c": 3}, "defs": [["S", "x[0]+x[1]"]],
      "cost": ["x[0]^2 + c*x[0]*S", "x[1]^2"], "F": ["2*x[0] + c*S + c*x[0]", "2*x[1] + sqrt(exp(log(4)))"]})J");
  const FileProblem prob = read_gnep_file(p);
  Vec F;
  prob.game->pseudo_gradient((Vec(2) << 1.5, -0.5).finished(), Vec(), F);
  EXPECT_DOUBLE_EQ(F(0), 3.0 + 3.0 + 4.5);
  EXPECT_DOUBLE_EQ(F(1), -1.0 + 2.0);
  EXPECT_DOUBLE_EQ(prob.game->cost(0, (Vec(2) << 1.5, -0.5).finished(), Vec()), 2.25 + 4.5);
  std::filesystem::remove_all(dir);
}

TEST(GnepReader, QuadraticConstraintsTangentAtTheSolution) {
  // Issue 17 item 5, class "VI with convex quadratic constraints" through the file reader (its
  // derivatives are finite differences): Fukushima's F (vi_fukushima1986) on the ellipsoid and
  // the unit ball, which lies inside it and touches it at (1, 0, 0). K is the ball and y* =
  // (1, 0, 0): F(y*) = (-1.8, 0, 0) = -1.8 y*, minus a normal of the ball (closed form). The
  // final natural residual must be a number meeting the tolerance, the status Solved.
  const auto dir = std::filesystem::temp_directory_path() / "coevo_gnep_reader_test3";
  std::filesystem::create_directories(dir);
  const auto p = dir / "tangent.json";
  std::ofstream(p) << R"J({"schema": "gnep-anchor/1", "class": "vi", "n": 3,
    "players": [{"name": "VI", "vars": [0, 1, 2]}],
    "F": ["2*x[0] + 0.2*x[0]^3 - 0.5*x[1] + 0.1*x[2] - 4", "-0.5*x[0] + x[1] + 0.1*x[1]^3 + 0.5",
          "0.5*x[0] - 0.2*x[1] + 2*x[2] - 0.5"],
    "local_nonlinear": [{"player": 0, "g": "x[0]^2 + 0.4*x[1]^2 + 0.6*x[2]^2 - 1"},
                        {"player": 0, "g": "x[0]^2 + x[1]^2 + x[2]^2 - 1"}]})J";
  const FileProblem prob = read_gnep_file(p);
  const Vec ystar = Vec::Unit(3, 0);
  auto residual_on_ball = [&](const Vec& y) {
    Vec F;
    prob.game->pseudo_gradient(y, Vec(), F);
    const Vec w = y - F;
    return (y - w / std::max(1.0, w.norm())).norm();
  };
  ASSERT_LE(residual_on_ball(ystar), 1e-14);
  Settings s;
  s.eps_abs = 1e-10;
  s.max_iter = 5000;
  for (Method m : {Method::Extragradient, Method::SolodovTseng}) {
    const Result r = solve(*prob.game, Vec(), m, s, Vec::Ones(3) / 3.0);
    SCOPED_TRACE(std::string(to_string(m)) + ": " + r.message);
    EXPECT_EQ(r.status, Status::Solved);
    ASSERT_TRUE(std::isfinite(r.info.natural_residual));
    EXPECT_LE(residual_on_ball(r.y), s.eps_abs);
    EXPECT_LE((r.y - ystar).norm(), 1e-8);
  }
  std::filesystem::remove_all(dir);
}

TEST(GnepReader, EmptyFeasibleSetIsReportedAsInfeasible) {
  const auto dir = std::filesystem::temp_directory_path() / "coevo_gnep_reader_test2";
  std::filesystem::create_directories(dir);
  const auto p = dir / "empty.json";
  std::ofstream(p) << R"J({"schema": "gnep-anchor/1", "class": "jointly_convex_gnep", "n": 2,
    "players": [{"name": "a", "vars": [0]}, {"name": "b", "vars": [1]}],
    "cost": ["x[0]^2", "x[1]^2"], "F": ["2*x[0]", "2*x[1]"],
    "bounds": {"lower": [0, 0], "upper": [1, 1]},
    "shared_linear": {"A": [[-1, -1]], "b": [-5]}})J";
  const FileProblem prob = read_gnep_file(p);
  const Result r = solve(*prob.game, Vec(), Method::SolodovTseng);
  EXPECT_EQ(r.status, Status::PrimalInfeasible);
  EXPECT_NE(r.message.find("shared_linear row 0"), std::string::npos) << r.message;
  std::filesystem::remove_all(dir);
}
