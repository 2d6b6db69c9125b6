// The instance reader and the game constants against the independently computed values in
// /work/shared/reference/*.reference.json (numpy/scipy), and against a dense second method.
#include "coevo/dynamics/case_study.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>

#include "coevo/core/errors.hpp"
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

TEST_P(ReferenceInstance, ReaderKeepsEveryField) {
  COEVO_REQUIRE_SHARED("reference");
  const auto inst = dyn::read_instance_json(ref_path(GetParam() + ".instance.json"));
  const auto j = load(ref_path(GetParam() + ".instance.json"));
  EXPECT_EQ(inst.N, j["N"].get<Index>());
  EXPECT_EQ(inst.m, j["m"].get<Index>());
  EXPECT_EQ(inst.n_F, j["nF"].get<Index>());
  EXPECT_EQ(inst.num_edges(), j["E"].get<Index>());
  EXPECT_EQ(inst.tau, j["tau"].get<double>());
  EXPECT_EQ(inst.A_F.coeff(3, 3), j["A"][3][3].get<double>());
  EXPECT_EQ(inst.B_F_dense(), Mat(inst.B_F));
  EXPECT_EQ(inst.xbar(inst.N - 1, 0), j["xbar"][inst.N - 1][0].get<double>());
  EXPECT_EQ(inst.budget(0), j["budget"][0].get<double>());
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
