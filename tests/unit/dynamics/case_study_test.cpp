// The instance reader and the game constants against the independently computed values in
// /work/shared/reference/*.reference.json (numpy/scipy), and against a dense second method.
#include "coevo/dynamics/case_study.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "coevo/core/errors.hpp"
#include "coevo/dynamics/instance_io.hpp"
#include "coevo/dynamics/market_generator.hpp"
#include "coevo/dynamics/spectral.hpp"
#include "shared_data.hpp"
#include "tolerances.hpp"

namespace {

using coevo::Index;
using coevo::Mat;
using coevo::Vec;
namespace dyn = coevo::dynamics;

std::string ref_path(const std::string& name) {
  return (coevo::test::shared_path("reference") / name).string();
}

nlohmann::json load(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

class ReferenceInstance : public ::testing::TestWithParam<std::string> {};

// ---- the file's content, parsed in the test (nlohmann::json and a hand-written Matrix Market
// reader), never through the library's readers ----

/// A row-major JSON list of rows as a dense matrix; fails the test on a ragged or wrong shape.
Mat json_rows(const nlohmann::json& j, Index rows, Index cols, const std::string& field) {
  Mat M = Mat::Constant(rows, cols, std::numeric_limits<double>::quiet_NaN());
  EXPECT_EQ(static_cast<Index>(j.size()), rows) << field;
  for (Index i = 0; i < std::min<Index>(rows, static_cast<Index>(j.size())); ++i) {
    const auto& row = j[static_cast<std::size_t>(i)];
    EXPECT_EQ(static_cast<Index>(row.size()), cols) << field << " row " << i;
    for (Index c = 0; c < std::min<Index>(cols, static_cast<Index>(row.size())); ++c)
      M(i, c) = row[static_cast<std::size_t>(c)].get<double>();
  }
  return M;
}

Vec json_vector(const nlohmann::json& j, Index n, const std::string& field) {
  Vec v = Vec::Constant(n, std::numeric_limits<double>::quiet_NaN());
  EXPECT_EQ(static_cast<Index>(j.size()), n) << field;
  for (Index i = 0; i < std::min<Index>(n, static_cast<Index>(j.size())); ++i)
    v(i) = j[static_cast<std::size_t>(i)].get<double>();
  return v;
}

/// a == b entry by entry (sizes first: Eigen's == needs equal sizes).
::testing::AssertionResult identical(const Mat& a, const Mat& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols())
    return ::testing::AssertionFailure() << a.rows() << " x " << a.cols() << " vs " << b.rows() << " x " << b.cols();
  for (Index i = 0; i < a.rows(); ++i)
    for (Index c = 0; c < a.cols(); ++c)
      if (!(a(i, c) == b(i, c)))
        return ::testing::AssertionFailure() << "entry (" << i << ", " << c << "): " << a(i, c) << " vs " << b(i, c);
  return ::testing::AssertionSuccess();
}

/// "coordinate real general", 1-based (docs/instance-format.md, "Matrix Market"), read by hand.
Mat read_mtx_by_hand(const std::filesystem::path& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << path;
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line.rfind("%%MatrixMarket matrix coordinate real general", 0), 0u) << path << ": " << line;
  while (std::getline(in, line) && (line.empty() || line[0] == '%')) {
  }
  std::istringstream head(line);
  long rows = -1, cols = -1, nnz = -1;
  head >> rows >> cols >> nnz;
  EXPECT_GE(rows, 0) << path;
  Mat M = Mat::Zero(rows, cols);
  long count = 0;
  long i = 0, c = 0;
  double value = 0.0;
  while (in >> i >> c >> value) {
    EXPECT_TRUE(i >= 1 && i <= rows && c >= 1 && c <= cols) << path << ": entry " << i << " " << c;
    if (i >= 1 && i <= rows && c >= 1 && c <= cols) M(i - 1, c - 1) += value;
    ++count;
  }
  EXPECT_EQ(count, nnz) << path;
  return M;
}

/// Every field of `inst` equals the instance file's content `j` (exactly: the reader and writer
/// keep every double bit for bit, docs/instance-format.md "Round trip").
void expect_every_field(const dyn::MarketInstance& inst, const nlohmann::json& j) {
  const Index N = j["N"].get<Index>(), m = j["m"].get<Index>(), nF = j["nF"].get<Index>();
  EXPECT_EQ(inst.N, N);
  EXPECT_EQ(inst.m, m);
  EXPECT_EQ(inst.n_F, nF);
  EXPECT_EQ(inst.num_edges(), j["E"].get<Index>());
  EXPECT_EQ(inst.seed, j["seed"].get<std::uint64_t>());
  EXPECT_EQ(inst.alpha, j["alpha"].get<double>());
  EXPECT_EQ(inst.tau, j["tau"].get<double>());
  EXPECT_EQ(inst.tau_rule, j["tau_rule"].get<std::string>());
  ASSERT_EQ(inst.edges.size(), j["edges"].size());
  for (std::size_t e = 0; e < inst.edges.size(); ++e) {
    EXPECT_EQ(inst.edges[e].first, j["edges"][e][0].get<Index>()) << "edge " << e;
    EXPECT_EQ(inst.edges[e].second, j["edges"][e][1].get<Index>()) << "edge " << e;
  }
  EXPECT_EQ(inst.influencer_type, j["infl_type"].get<std::vector<std::string>>());
  EXPECT_TRUE(identical(inst.W_FI_dense(), json_rows(j["W_FI"], nF, m, "W_FI")));
  EXPECT_TRUE(identical(inst.A_F_dense(), json_rows(j["A"], nF, nF, "A")));
  EXPECT_TRUE(identical(inst.B_F_dense(), json_rows(j["B"], nF, m, "B")));
  EXPECT_TRUE(identical(inst.r, json_vector(j["r"], N, "r")));
  EXPECT_TRUE(identical(inst.q, json_vector(j["q"], N, "q")));
  EXPECT_TRUE(identical(inst.p, json_vector(j["p"], N, "p")));
  EXPECT_TRUE(identical(inst.upsilon, json_vector(j["upsilon"], N, "upsilon")));
  EXPECT_TRUE(identical(inst.varrho, json_vector(j["varrho"], N, "varrho")));
  EXPECT_TRUE(identical(inst.budget, json_vector(j["budget"], N, "budget")));
  EXPECT_TRUE(identical(inst.iota, json_vector(j["iota"], m, "iota")));
  EXPECT_TRUE(identical(inst.xbar, json_rows(j["xbar"], N, nF, "xbar")));
  EXPECT_TRUE(identical(inst.xmax, json_vector(j["xmax"], nF, "xmax")));
}

TEST_P(ReferenceInstance, ReaderKeepsEveryField) {
  COEVO_REQUIRE_SHARED("reference");
  const auto j = load(ref_path(GetParam() + ".instance.json"));
  expect_every_field(dyn::read_instance_json(ref_path(GetParam() + ".instance.json")), j);
  expect_every_field(dyn::read_instance(ref_path(GetParam() + ".instance.json")), j);
  // the file's own consistency, which the reader's fields inherit: B = tau W_FI (eq:LTI_network)
  const Index nF = j["nF"].get<Index>(), m = j["m"].get<Index>();
  const Mat B = json_rows(j["B"], nF, m, "B"), W = json_rows(j["W_FI"], nF, m, "W_FI");
  EXPECT_LE((B - j["tau"].get<double>() * W).cwiseAbs().maxCoeff(), 1e-15 * W.cwiseAbs().maxCoeff());
}

// The writer's files (docs/instance-format.md layout), read by hand, hold the shared file's content.
TEST_P(ReferenceInstance, WrittenFilesHoldEveryFieldReadByHand) {
  COEVO_REQUIRE_SHARED("reference");
  const auto j = load(ref_path(GetParam() + ".instance.json"));
  const auto dir = std::filesystem::temp_directory_path() / ("coevo_case_study_written_" + GetParam());
  std::filesystem::remove_all(dir);
  dyn::write_instance(dyn::read_instance_json(ref_path(GetParam() + ".instance.json")), dir.string());
  const Index N = j["N"].get<Index>(), m = j["m"].get<Index>(), nF = j["nF"].get<Index>();
  EXPECT_TRUE(identical(read_mtx_by_hand(dir / "A_F.mtx"), json_rows(j["A"], nF, nF, "A")));
  EXPECT_TRUE(identical(read_mtx_by_hand(dir / "B_F.mtx"), json_rows(j["B"], nF, m, "B")));
  EXPECT_TRUE(identical(read_mtx_by_hand(dir / "W_FI.mtx"), json_rows(j["W_FI"], nF, m, "W_FI")));
  // edges.txt: "i j" per line, '#' / '%' comments
  std::ifstream edges(dir / "edges.txt");
  std::vector<std::pair<Index, Index>> got;
  for (std::string line; std::getline(edges, line);) {
    if (line.empty() || line[0] == '#' || line[0] == '%') continue;
    std::istringstream ls(line);
    Index a = -1, b = -1;
    ls >> a >> b;
    got.emplace_back(a, b);
  }
  ASSERT_EQ(got.size(), j["edges"].size());
  for (std::size_t e = 0; e < got.size(); ++e) {
    EXPECT_EQ(got[e].first, j["edges"][e][0].get<Index>()) << "edge " << e;
    EXPECT_EQ(got[e].second, j["edges"][e][1].get<Index>()) << "edge " << e;
  }
  // instance.json: the scalars and per-firm data, and the targets (constant rows: one number each)
  const auto w = load((dir / "instance.json").string());
  for (const char* key : {"N", "m", "nF", "E", "seed"}) EXPECT_EQ(w[key].get<Index>(), j[key].get<Index>()) << key;
  for (const char* key : {"alpha", "tau"}) EXPECT_EQ(w[key].get<double>(), j[key].get<double>()) << key;
  for (const char* key : {"r", "q", "p", "upsilon", "varrho", "budget"})
    EXPECT_TRUE(identical(json_vector(w[key], N, key), json_vector(j[key], N, key))) << key;
  EXPECT_TRUE(identical(json_vector(w["iota"], m, "iota"), json_vector(j["iota"], m, "iota")));
  const Mat xbar = json_rows(j["xbar"], N, nF, "xbar");
  if (w["xbar"].is_string()) {
    EXPECT_TRUE(identical(read_mtx_by_hand(dir / w["xbar"].get<std::string>()), xbar));
  } else {
    ASSERT_EQ(static_cast<Index>(w["xbar"].size()), N);
    for (Index i = 0; i < N; ++i) {
      const auto& wi = w["xbar"][static_cast<std::size_t>(i)];
      const Vec row = wi.is_number() ? Vec(Vec::Constant(nF, wi.get<double>())) : json_vector(wi, nF, "xbar row");
      EXPECT_TRUE(identical(row, Vec(xbar.row(i).transpose()))) << "xbar row " << i;
    }
  }
  const Vec xmax = json_vector(j["xmax"], nF, "xmax");
  Vec written_xmax;
  if (w["xmax"].is_number()) {
    written_xmax = Vec::Constant(nF, w["xmax"].get<double>());
  } else if (w["xmax"].is_string()) {
    written_xmax = read_mtx_by_hand(dir / w["xmax"].get<std::string>()).col(0);
  } else {
    written_xmax = json_vector(w["xmax"], nF, "xmax");
  }
  EXPECT_TRUE(identical(written_xmax, xmax));
  // and the library reads its own files back to the shared file's content
  expect_every_field(dyn::read_instance(dir.string()), j);
}

TEST_P(ReferenceInstance, GameConstantsMatchReference) {
  COEVO_REQUIRE_SHARED("reference");
  const auto inst = dyn::read_instance_json(ref_path(GetParam() + ".instance.json"));
  const auto r = load(ref_path(GetParam() + ".reference.json"));
  EXPECT_NEAR(dyn::spectral_radius(inst.A_F), r["spectral_radius_A"].get<double>(), 1e-12);
  EXPECT_NEAR(dyn::theta_hat(inst), r["theta_hat"].get<double>(), 1e-12);
  for (const auto& [key, value] : r["eta"].items()) {
    const double omega = std::stod(key);
    EXPECT_NEAR(dyn::eta(inst, omega), value.get<double>(), 1e-12) << "omega = " << omega;
    const auto c = dyn::game_constants(inst, omega);
    EXPECT_NEAR(c.eta, value.get<double>(), 1e-12);
    EXPECT_NEAR(c.theta_hat, r["theta_hat"].get<double>(), 1e-12);
  }
}

INSTANTIATE_TEST_SUITE_P(Shared, ReferenceInstance, ::testing::Values("small_n20", "medium_n50"));

TEST(GameConstants, ThetaHatFromAKnownNorm) {
  // theta_hat(inst, ||A_F||) is theta_hat(inst) when given the norm, and ||A_F|| by Lanczos
  // (n_F = 400, above the dense threshold) agrees with the dense eigenvalues
  dyn::MarketSettings s;
  s.n_F = 400;
  s.num_edges = 1600;
  const auto inst = dyn::generate_market(s);
  const double lanczos = dyn::spectral_norm(inst.A_F);
  EXPECT_EQ(dyn::theta_hat(inst, lanczos), dyn::theta_hat(inst));
  Eigen::SelfAdjointEigenSolver<Mat> es(inst.A_F_dense(), Eigen::EigenvaluesOnly);
  const double dense = es.eigenvalues().cwiseAbs().maxCoeff();
  EXPECT_NEAR(dyn::theta_hat(inst, dense), dyn::theta_hat(inst), 1e-11 * dyn::theta_hat(inst));
  EXPECT_THROW((void)dyn::theta_hat(inst, -1.0), coevo::invalid_input);
  EXPECT_THROW((void)dyn::theta_hat(inst, std::numeric_limits<double>::quiet_NaN()), coevo::invalid_input);
}

// Second method: the full Np x Np Jacobian, formed densely from its definition.
TEST(GameConstants, EtaAndEllEqualDenseJacobian) {
  COEVO_REQUIRE_SHARED("reference");
  const auto inst = dyn::read_instance_json(ref_path("medium_n50.instance.json"));
  const Mat B = inst.B_F_dense();
  const Index N = inst.N, m = inst.m;
  for (double omega : {0.3, 1.0, 2.5}) {
    Mat J(N * m, N * m);
    for (Index i = 0; i < N; ++i)
      for (Index k = 0; k < N; ++k) {
        J.block(i * m, k * m, m, m) = omega * omega * inst.q(i) * B.transpose() * B;
        if (i == k) J.block(i * m, k * m, m, m).diagonal().array() += inst.r(i);
      }
    const Mat S = 0.5 * (J + J.transpose());
    Eigen::SelfAdjointEigenSolver<Mat> es(S);
    Eigen::JacobiSVD<Mat> svd(J);
    const auto c = dyn::game_constants(inst, omega);
    EXPECT_NEAR(c.eta, es.eigenvalues()(0), 1e-10 * c.ell);
    EXPECT_NEAR(c.ell, svd.singularValues()(0), 1e-10 * c.ell);
  }
}

// Malformed files: the message names the file, the field and the problem.
class Malformed : public ::testing::Test {
 protected:
  std::filesystem::path dir = std::filesystem::temp_directory_path() / "coevo_case_study_test";
  void SetUp() override { std::filesystem::create_directories(dir); }
  std::string write(const std::string& name, const nlohmann::json& j) {
    const auto path = (dir / name).string();
    std::ofstream(path) << j.dump();
    return path;
  }
  static std::string message(const std::string& path) {
    try {
      (void)dyn::read_instance_json(path);
    } catch (const coevo::parse_error& e) {
      return e.what();
    }
    return "no error";
  }
};

TEST_F(Malformed, ShortRowNamesFileFieldAndRow) {
  COEVO_REQUIRE_SHARED("reference");
  auto j = load(ref_path("small_n20.instance.json"));
  j["A"][3].erase(0);
  const auto path = write("short_row.json", j);
  const auto msg = message(path);
  EXPECT_NE(msg.find(path), std::string::npos) << msg;
  EXPECT_NE(msg.find("field 'A'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("row 3 has 19 entries, expected 20"), std::string::npos) << msg;
}

TEST_F(Malformed, MissingWrongTypeAndOutOfRange) {
  COEVO_REQUIRE_SHARED("reference");
  const auto base = load(ref_path("small_n20.instance.json"));
  auto j = base;
  j.erase("iota");
  auto msg = message(write("missing.json", j));
  EXPECT_NE(msg.find("field 'iota': missing"), std::string::npos) << msg;
  j = base;
  j["alpha"] = "high";
  msg = message(write("type.json", j));
  EXPECT_NE(msg.find("field 'alpha': expected a number"), std::string::npos) << msg;
  j = base;
  j["edges"][5] = {0, 20};
  msg = message(write("edge.json", j));
  EXPECT_NE(msg.find("field 'edges': entry 5"), std::string::npos) << msg;
  EXPECT_NE(msg.find("outside [0, 20)"), std::string::npos) << msg;
  j = base;
  j["E"] = 79;
  msg = message(write("count.json", j));
  EXPECT_NE(msg.find("field 'E'"), std::string::npos) << msg;
  j = base;
  j["r"][1] = -1.0;
  msg = message(write("neg.json", j));
  EXPECT_NE(msg.find("r(1) must be finite and > 0"), std::string::npos) << msg;
  msg = message((dir / "does_not_exist.json").string());
  EXPECT_NE(msg.find("cannot open"), std::string::npos) << msg;
  std::ofstream(dir / "bad.json") << "{ \"N\": 3, ";
  msg = message((dir / "bad.json").string());
  EXPECT_NE(msg.find("not valid JSON"), std::string::npos) << msg;
}

}  // namespace
