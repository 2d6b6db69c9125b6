// coevo-problem/1: round trips (inline and Matrix Market), every shape of every field, and the
// refusals (unknown fields, wrong sizes, bad schema, limits, files from memory), each naming the
// source and the field.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include "coevo/core/errors.hpp"
#include "coevo/dynamics/market_generator.hpp"
#include "coevo/problem/io.hpp"
#include "coevo/problem/market.hpp"
#include "problem_fixtures.hpp"

namespace {

using coevo::Index;
using coevo::Mat;
using coevo::Vec;
namespace pr = coevo::problem;
namespace fs = std::filesystem;
using ::testing::HasSubstr;
using json = nlohmann::json;

fs::path scratch(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("coevo_problem_io_" + std::to_string(::getpid())) / name;
  fs::create_directories(d);
  return d;
}

bool same_set(const coevo::gne::Set& a, const coevo::gne::Set& b) {
  if (a.index() != b.index()) return false;
  if (const auto* x = std::get_if<coevo::gne::Box>(&a)) {
    const auto& y = std::get<coevo::gne::Box>(b);
    return x->lower == y.lower && x->upper == y.upper;
  }
  if (const auto* x = std::get_if<coevo::gne::BudgetSet>(&a)) {
    const auto& y = std::get<coevo::gne::BudgetSet>(b);
    return x->n == y.n && x->b == y.b;
  }
  if (const auto* x = std::get_if<coevo::gne::Orthant>(&a)) return x->n == std::get<coevo::gne::Orthant>(b).n;
  return true;
}

void expect_equal(const pr::Problem& a, const pr::Problem& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(Mat(a.A), Mat(b.A));
  EXPECT_EQ(Mat(a.B), Mat(b.B));
  EXPECT_EQ(a.x0, b.x0);
  ASSERT_EQ(a.N(), b.N());
  for (Index i = 0; i < a.N(); ++i) {
    const auto &x = a.agents[static_cast<std::size_t>(i)], &y = b.agents[static_cast<std::size_t>(i)];
    EXPECT_EQ(x.name, y.name);
    EXPECT_EQ(x.Kbar, y.Kbar);
    EXPECT_EQ(x.Q.kind, y.Q.kind);
    EXPECT_EQ(x.Q.s, y.Q.s);
    EXPECT_EQ(x.Q.diag, y.Q.diag);
    EXPECT_EQ(x.Q.dense, y.Q.dense);
    EXPECT_EQ(x.xbar, y.xbar);
    EXPECT_EQ(std::get<pr::QuadraticCost>(x.cost).R, std::get<pr::QuadraticCost>(y.cost).R);
    EXPECT_EQ(std::get<pr::QuadraticCost>(x.cost).r, std::get<pr::QuadraticCost>(y.cost).r);
    EXPECT_TRUE(same_set(x.local, y.local)) << "agent " << i;
    ASSERT_EQ(x.polyhedron.has_value(), y.polyhedron.has_value());
    if (x.polyhedron) {
      EXPECT_EQ(x.polyhedron->G, y.polyhedron->G);
      EXPECT_EQ(x.polyhedron->h, y.polyhedron->h);
    }
  }
  ASSERT_EQ(a.shared.size(), b.shared.size());
  for (std::size_t k = 0; k < a.shared.size(); ++k) {
    EXPECT_EQ(Mat(a.shared[k].C), Mat(b.shared[k].C));
    EXPECT_EQ(a.shared[k].d, b.shared[k].d);
    EXPECT_EQ(Mat(a.shared[k].E), Mat(b.shared[k].E));
    EXPECT_EQ(a.shared[k].names, b.shared[k].names);
  }
  ASSERT_EQ(a.next_state_bounds.has_value(), b.next_state_bounds.has_value());
  if (a.next_state_bounds) {
    EXPECT_EQ(a.next_state_bounds->lower, b.next_state_bounds->lower);
    EXPECT_EQ(a.next_state_bounds->upper, b.next_state_bounds->upper);
  }
}

TEST(ProblemIo, RoundTripIsExact) {
  auto pb = coevo::test::random_problem(5, 3, {2, 4, 3}, 42, false);
  pb.agents[1].polyhedron = pr::LocalRows{Mat::Ones(2, 4), Vec::Constant(2, 1.0 / 3.0)};
  pb.agents[2].local = coevo::gne::BudgetSet{3, 0.1};
  pb.shared[0].names = {"first row", "second row"};
  pb.next_state_bounds = pr::StateBounds{Vec::Constant(5, -std::numeric_limits<double>::infinity()), Vec::Constant(5, 2.5)};
  pb.next_state_bounds->lower(1) = -1.0 / 7.0;
  expect_equal(pb, pr::parse_problem(pr::format_problem(pb), "text"));
  const auto dir = scratch("roundtrip");
  pr::write_problem(pb, (dir / "p.json").string());
  expect_equal(pb, pr::read_problem((dir / "p.json").string()));
  pr::write_problem(pb, (dir / "q.json").string(), {.external_matrices = true});
  EXPECT_TRUE(fs::exists(dir / "q.A.mtx"));
  EXPECT_TRUE(fs::exists(dir / "q.B.mtx"));
  expect_equal(pb, pr::read_problem((dir / "q.json").string()));
  // the Matrix Market names are refused from memory (no base directory)
  std::ifstream in(dir / "q.json");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_THAT([&] { (void)pr::parse_problem(text, "mem"); },
              ::testing::ThrowsMessage<coevo::parse_error>(HasSubstr("mem: field 'A': names the file 'q.A.mtx'")));
  expect_equal(pb, pr::parse_problem(text, "mem", dir.string()));
}

TEST(ProblemIo, MarketRoundTrip) {
  coevo::dynamics::MarketSettings s;
  s.N = 3;
  s.m = 4;
  s.n_F = 25;
  s.num_edges = 60;
  const auto pb = pr::from_market(coevo::dynamics::generate_market(s));
  const auto text = pr::format_problem(pb);
  EXPECT_THAT(text, HasSubstr("\"Kbar\": \"identity\""));
  expect_equal(pb, pr::parse_problem(text, "market"));
}

const char* kSmall = R"({
  "schema": "coevo-problem/1", "name": "two players", "n": 2, "m": 1,
  "A": [[0.5, 0.1], [0.0, 0.4]],
  "B": {"rows": 2, "cols": 1, "entries": [[0, 0, 1.0], [1, 0, 0.5]]},
  "x0": 0.25,
  "agents": [
    {"name": "one", "p": 1, "Kbar": "identity", "Q": 2.0, "xbar": [1, 0], "R": 1.5, "r": [0.1],
     "local": {"type": "box", "lower": [0], "upper": [null]}},
    {"p": 2, "Kbar": [[1.0, 0.5]], "Q": {"diagonal": [1, 2]}, "xbar": 0.5, "R": [[2, 0], [0, 3]],
     "local": {"type": "budget", "b": 4}, "polyhedron": {"G": [[1, -1]], "h": [0.5]}}
  ],
  "shared": [{"C": [[1, 1, 1]], "d": [3], "E": [[0.1, 0]], "names": ["cap"]}],
  "next_state_bounds": {"upper": 10}
})";

TEST(ProblemIo, EveryShapeOfTheSmallExample) {
  const auto pb = pr::parse_problem(kSmall, "small");
  EXPECT_EQ(pb.name, "two players");
  EXPECT_EQ(pb.N(), 2);
  EXPECT_EQ(pb.p(), 3);
  EXPECT_EQ(pb.x0, Vec::Constant(2, 0.25));
  EXPECT_EQ(Mat(pb.B)(1, 0), 0.5);
  EXPECT_EQ(pb.agents[0].Kbar, Mat::Identity(1, 1));
  EXPECT_EQ(std::get<pr::QuadraticCost>(pb.agents[0].cost).R, 1.5 * Mat::Identity(1, 1));
  const auto& box = std::get<coevo::gne::Box>(pb.agents[0].local);
  EXPECT_EQ(box.lower(0), 0.0);
  EXPECT_TRUE(std::isinf(box.upper(0)));
  EXPECT_EQ(pb.agents[1].Q.kind, coevo::gne::Weight::Kind::Diagonal);
  EXPECT_EQ(pb.agents[1].xbar, Vec::Constant(2, 0.5));
  EXPECT_EQ(std::get<coevo::gne::BudgetSet>(pb.agents[1].local).b, 4.0);
  EXPECT_EQ(pb.agents[1].polyhedron->G(0, 1), -1.0);
  EXPECT_EQ(Mat(pb.shared[0].E)(0, 0), 0.1);
  EXPECT_EQ(pb.shared[0].names, std::vector<std::string>{"cap"});
  EXPECT_TRUE(std::isinf(pb.next_state_bounds->lower(0)));
  EXPECT_EQ(pb.next_state_bounds->upper(1), 10.0);
}

std::string error_of(const json& doc, const pr::ReadOptions& opt = {}) {
  try {
    (void)pr::parse_problem(doc.dump(), "bad.json", {}, opt);
  } catch (const coevo::parse_error& e) {
    return e.what();
  }
  return "(no parse_error)";
}

TEST(ProblemIo, RefusalsNameTheSourceAndTheField) {
  const json good = json::parse(kSmall);
  auto with = [&](auto edit) {
    json d = good;
    edit(d);
    return error_of(d);
  };
  EXPECT_THAT(with([](json& d) { d["colour"] = 1; }), HasSubstr("bad.json: field 'colour': unknown field"));
  EXPECT_THAT(with([](json& d) { d["agents"][1]["weight"] = 1; }), HasSubstr("bad.json: agents[1]: field 'weight': unknown field"));
  EXPECT_THAT(with([](json& d) { d["schema"] = "coevo-problem/2"; }), HasSubstr("field 'schema': expected \"coevo-problem/1\""));
  EXPECT_THAT(with([](json& d) { d.erase("schema"); }), HasSubstr("field 'schema': missing"));
  EXPECT_THAT(with([](json& d) { d["A"] = json::parse("[[0.5, 0.1]]"); }), HasSubstr("field 'A': has 1 rows, expected 2"));
  EXPECT_THAT(with([](json& d) { d["A"][1] = json::parse("[0.5]"); }), HasSubstr("field 'A': row 1 has 1 entries, expected 2"));
  EXPECT_THAT(with([](json& d) { d["A"][1][0] = "x"; }), HasSubstr("field 'A': entry (1, 0) is not a number"));
  EXPECT_THAT(with([](json& d) { d["B"]["entries"][1] = json::parse("[2, 0, 1.0]"); }), HasSubstr("lies outside the 2 x 1 matrix"));
  EXPECT_THAT(with([](json& d) { d["B"]["rows"] = 3; }), HasSubstr("field 'B': is declared 3 x 1, expected 2 x 1"));
  EXPECT_THAT(with([](json& d) { d["agents"][1]["Kbar"] = json::parse("[[1.0, 0.5, 2.0]]"); }),
              HasSubstr("agents[1]: field 'Kbar': row 0 has 3 entries, expected 2"));
  EXPECT_THAT(with([](json& d) { d["agents"][1]["Kbar"] = "identity"; }), HasSubstr("agents[1]: field 'Kbar': \"identity\" needs p = m = 1"));
  EXPECT_THAT(with([](json& d) { d["agents"][0]["local"]["type"] = "cube"; }), HasSubstr("agents[0]: field 'local': field 'type': expected one of"));
  EXPECT_THAT(with([](json& d) { d["agents"][1]["R"] = json::parse("[[2, 1], [0, 3]]"); }),
              HasSubstr("bad.json: Problem: agents[1].R: expected a symmetric matrix"));
  EXPECT_THAT(with([](json& d) { d["agents"][0]["Q"] = -1; }), HasSubstr("agents[0] (one).Q: expected a weight >= 0"));
  EXPECT_THAT(with([](json& d) { d["shared"][0]["C"] = json::parse("[[1, 1]]"); }), HasSubstr("shared[0]: field 'C': row 0 has 2 entries, expected 3"));
  EXPECT_THAT(with([](json& d) { d["agents"] = json::array(); }), HasSubstr("field 'agents': expected a non-empty list"));
  EXPECT_THAT(with([](json& d) { d["n"] = 0; }), HasSubstr("field 'n': expected a positive integer"));
  EXPECT_THAT(with([](json& d) { d["next_state_bounds"]["lower"] = 11; }), HasSubstr("next_state_bounds: expected lower <= upper"));
  EXPECT_THAT(error_of(json::parse(kSmall), {.max_dimension = 1}), HasSubstr("field 'n': 2 exceeds the reader limit max_dimension = 1"));
  EXPECT_THAT(error_of(json::parse(kSmall), {.max_dense_entries = 3}),
              HasSubstr("field 'R': a dense 2 x 2 matrix exceeds the reader limit max_dense_entries = 3"));
  {
    json d = good;
    d["n"] = 10000000;  // declared far beyond the data: refused on the row count, nothing allocated
    EXPECT_THAT(error_of(d), HasSubstr("field 'A': has 2 rows, expected 10000000"));
  }
  EXPECT_THROW((void)pr::parse_problem("{\"schema\": ", "trunc"), coevo::parse_error);
  EXPECT_THROW((void)pr::read_problem("/nonexistent/dir/p.json"), coevo::parse_error);
}

TEST(ProblemIo, TheDocsExampleParses) {
  // docs/problem-format.md carries kSmall's content as its example; keep them in step
  const fs::path doc = fs::path(COEVO_SOURCE_DIR) / "docs" / "problem-format.md";
  std::ifstream in(doc);
  ASSERT_TRUE(in) << doc;
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto begin = text.find("```json\n");
  ASSERT_NE(begin, std::string::npos);
  const auto end = text.find("```", begin + 8);
  const auto pb = pr::parse_problem(text.substr(begin + 8, end - begin - 8), "docs/problem-format.md");
  expect_equal(pb, pr::parse_problem(kSmall, "small"));
}

}  // namespace
