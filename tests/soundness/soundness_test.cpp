// Randomized "no false certificates" test (issue 8 part 4; method and figures in docs/soundness.md).
//
// Two instance families, each drawn from a fixed seed (reproducible):
//  - Market: case-study instances from dynamics::generate_market with random N, m, n_F, |E|,
//    alpha, tau rule and factor, and a random stress factor on the firms' weights q (so that the
//    certified omega is often < 1); every registry method ("exact", "reduced", "full" on small
//    n_F) and the underlying APIs (smallest_rho, bisection search, improved search, Algorithm 2,
//    reduced design, the full S-procedure, the exact design with the frequency-bound backing,
//    best_rate for eq:LMI).
//  - Random LTI: random Schur A (general, non-normal, or symmetric), random B, a quadratic game
//    with eta > 0 and box (or no) local sets, built directly: light-touch searches, the exact
//    design (level set / two-point, Riccati X and frequency bound) and best_rate with a random
//    nonnegative gain K (eq:LMI with a general K).
// rho is drawn at random above the spectral radius, just above the certified minimum
// (rho_min(omega) (1 + 1e-7)) and close to the spectral radius (where the certified omega < 1:
// the returned omega is at the certified maximum): where a false certificate would show.
//
// Quick variant: the defaults below (label soundness, runs in CI). Long variant:
//   COEVO_SOUNDNESS_INSTANCES=60 build/tests/soundness/coevo_soundness_tests
#include <gtest/gtest.h>

#include <iostream>
#include <optional>

#include "coevo/certificate/exact_design.hpp"
#include "coevo/certificate/light_touch.hpp"
#include "coevo/certificate/network.hpp"
#include "coevo/certificate/stability.hpp"
#include "coevo/coevolution/certificates.hpp"
#include "coevo/coevolution/market_game.hpp"
#include "coevo/core/timer.hpp"
#include "coevo/dynamics/market_generator.hpp"
#include "soundness.hpp"

namespace {

using namespace coevo;
using namespace coevo::soundness;
namespace cert = coevo::certificate;
namespace co = coevo::coevolution;
namespace dyn = coevo::dynamics;

double uniform(std::mt19937_64& rng, double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); }
Index uniform_int(std::mt19937_64& rng, Index a, Index b) {
  return std::uniform_int_distribution<Index>(a, b)(rng);
}

/// Claims gathered per omega (the game, hence the trajectories, depend on omega only).
struct ClaimsByOmega {
  std::map<double, std::vector<SimClaim>> groups;
  void add(double omega, std::string method, double rho, Mat X) {
    if (!(omega > 0.0) || X.size() == 0) return;
    groups[omega].push_back({std::move(method), rho, std::move(X)});
  }
};

std::string where(std::uint64_t seed, double omega, double rho) {
  std::ostringstream os;
  os << "instance seed " << seed << ", omega " << std::setprecision(17) << omega << ", rho " << rho;
  return os.str();
}

/// The library's reported margin must be reproduced (not overstated) by the independent check.
LmiCheck against_reported(LmiCheck c, double reported) {
  // The two margins are the same eigenvalue of the same matrix up to the constants' accuracy.
  const double slack = 1e-8 * std::max(1.0, std::abs(reported));
  if (c.holds && c.raw_margin < reported - slack) {
    c.holds = false;
    c.detail += "; the reported margin " + std::to_string(reported) + " is not reproduced";
  }
  return c;
}

/// A frequency-bound claim (no X) at (omega, rho) also gets an X for check (1) on eq:LMI_test and
/// for the simulation: the Riccati X of the default exact design at the same rho, whose omega is
/// >= omega. That is legitimate because a fixed (X, lambda) of eq:LMI_test at omega' also holds at
/// every omega <= omega' (in the compressed form the (2,2) block -lambda/omega^2 I only decreases
/// and c(omega) omega increases in omega, docs/certificates.md "Monotonicity").
void frequency_claim(Tally& tally, ClaimsByOmega& claims, const LightTouchData& d, const cert::ExactResult& fr,
                     const cert::ExactResult& riccati, double rho, const std::string& at) {
  tally.claim("exact_frequency", check_frequency_condition(d, fr.omega_certified, rho), at);
  if (riccati.verified && riccati.backing == cert::Backing::RiccatiLmi && riccati.omega_certified >= fr.omega_certified) {
    tally.claim("exact_frequency+X", check_lmi_test(d, fr.omega_certified, rho, riccati.X, riccati.lambda), at);
    claims.add(fr.omega_certified, "exact_frequency+X", rho, riccati.X);
  }
}

// Minimum claims per method and instance (Tally::expect_clean). Set to about half of what the
// methods claim per instance in the quick and the long runs (the smaller of the two rates,
// docs/soundness.md section 3), so that a method that stops claiming fails the run.
const std::map<std::string, double> kMarketMinClaims{
    {"exact", 1.4}, {"full", 0.5}, {"exact_frequency", 0.5}, {"exact_frequency+X", 0.5}, {"smallest_rho", 0.35},
    {"reduced_design", 0.3}, {"bisection", 0.2}, {"improved_search", 0.2}, {"s_procedure", 0.2},
    {"best_rate", 0.15}, {"reduced", 0.08}, {"algorithm2", 0.025}};
const std::map<std::string, double> kRandomMinClaims{
    {"exact", 1.1}, {"light_touch", 1.0}, {"bisection", 0.5}, {"exact_frequency", 0.3},
    {"exact_frequency+X", 0.3}, {"smallest_rho", 0.3}, {"best_rate", 0.2}, {"improved_search", 0.15}};

// ============================================================================================
// Market family
// ============================================================================================

struct MarketCase {
  dyn::MarketInstance inst;
  std::uint64_t seed = 0;
  bool income_limits = true;
};

MarketCase draw_market(std::mt19937_64& rng, Index max_n) {
  for (;;) {
    dyn::MarketSettings s;
    s.N = uniform_int(rng, 2, 4);
    s.m = uniform_int(rng, 1, 3);
    s.n_F = uniform_int(rng, 5, max_n);
    s.num_edges = s.n_F - 1 + uniform_int(rng, 0, s.n_F);
    s.alpha = uniform(rng, 0.3, 0.9);
    s.tau_rule = uniform(rng, 0, 1) < 0.5 ? dyn::TauRule::Full : dyn::TauRule::Follower;
    s.tau_factor = uniform(rng, 0.4, s.tau_rule == dyn::TauRule::Full ? 1.9 : 1.0 + s.alpha - 0.05);
    // Every other draw a slow network (alpha + tau lambda_max(L_F) < 1), where the reduced
    // certificate of th:decomposition can hold (it covers every Delta_1 with ||Delta_1|| <= delta_1).
    if (uniform(rng, 0, 1) < 0.5) s.tau_factor = uniform(rng, 0.1, 0.9) * (1.0 - s.alpha);
    s.seed = rng();
    MarketCase mc;
    try {
      mc.inst = dyn::generate_market(s);
    } catch (const std::invalid_argument&) {
      continue;  // A_F not Schur for this draw
    }
    mc.seed = s.seed;
    // Stress: larger q makes theta_hat / eta larger and the certified omega < 1; keep eta(1) > 0
    // (eta is concave in omega^2, so eta > 0 on [0, 1]).
    const double qs = std::pow(10.0, uniform(rng, 0.0, 2.0));
    const Vec q0 = mc.inst.q;
    mc.inst.q = q0 * qs;
    if (!(light_touch_data(mc.inst).eta(1.0) > 0.0)) mc.inst.q = q0;
    mc.income_limits = uniform(rng, 0, 1) < 0.5;
    return mc;
  }
}

struct MarketBudget {
  Index max_n = 14;       ///< n_F drawn in [5, max_n]
  Index full_max_n = 9;   ///< the SDP methods only below this n_F
  int random_inits = 2;   ///< random initial directions per omega group (plus eigenvectors of X)
  int max_groups = 1000;  ///< omega groups simulated per instance (all)
};

void run_market_instance(const MarketCase& mc, const MarketBudget& b, const co::CertificateRegistry& registry,
                         std::mt19937_64& rng, Tally& tally) {
  const auto& inst = mc.inst;
  const Index n = inst.n_F;
  const LightTouchData ltd = light_touch_data(inst);
  NetworkData net{ltd, inst.alpha};
  const double sr = spectral_radius(ltd.A);
  const bool small = n <= b.full_max_n;
  ClaimsByOmega claims;

  // rho values: random, just above the certified minimum at omega = 1 (exact), near sr.
  std::vector<double> rhos{sr + uniform(rng, 0.05, 0.6) * (1.0 - sr), sr + 0.01 * (1.0 - sr)};
  const double eta_lib_1 = dyn::eta(inst, 1.0);
  {
    cert::ExactDesigner d;
    d.setup(inst.A_F, inst.B_F_dense(), static_cast<int>(inst.N), dyn::theta_hat(inst),
            [&inst](double w) { return dyn::eta(inst, w); });
    const auto rm = d.rho_min(1.0);
    if (rm.rho < 0.98 && !rm.at_spectral_radius) rhos.push_back(rm.rho * (1.0 + 1e-7));
  }
  (void)eta_lib_1;

  for (const double rho : rhos) {
    for (const auto& m : registry.methods()) {
      if (m.name == "full" && !small) continue;
      const co::CertifiedGain g = m.largest_omega(inst, rho);
      if (!(g.verified && g.omega > 0.0)) {
        ++tally.declined[m.name];
        continue;
      }
      const std::string at = where(mc.seed, g.omega, rho);
      // Rebuild the variables behind the registry's answer with the same call it makes.
      if (m.name == "exact") {
        // as src/coevolution/certificate_methods.cpp: theta_hat from the designer's ||A_F||
        cert::ExactDesigner d;
        d.setup(
            inst.A_F, inst.B_F_dense(), static_cast<int>(inst.N),
            [&inst](double norm_A_F) { return dyn::theta_hat(inst, norm_A_F); }, dyn::eta_function(inst));
        const auto r = d.solve(rho);
        EXPECT_EQ(r.omega_certified, g.omega) << at;
        if (r.backing == cert::Backing::RiccatiLmi) {
          tally.claim("exact", check_lmi_test(ltd, g.omega, rho, r.X, r.lambda), at);
          claims.add(g.omega, "exact", rho, r.X);
        } else {
          tally.claim("exact", check_frequency_condition(ltd, g.omega, rho), at);
        }
      } else if (m.name == "reduced") {
        const auto np = cert::NetworkProblem::from(inst);
        const auto r = cert::reduced_largest_omega(np, cert::network_deltas(np), rho);
        EXPECT_EQ(r.omega, g.omega) << at;
        const auto& c = r.certificate;
        const ReducedVars v{c.chi, c.lambda, c.r1, c.r2, c.t1, c.t2};
        tally.claim("reduced", check_reduced(net, g.omega, rho, v), at);
        claims.add(g.omega, "reduced", rho, c.chi * Mat::Identity(n, n));
      } else if (m.name == "full") {
        const auto r = cert::largest_omega(cert::LightTouchProblem::from(inst), rho);
        EXPECT_EQ(r.omega, g.omega) << at;
        tally.claim("full", against_reported(check_lmi_test(ltd, g.omega, rho, r.certificate.X, r.certificate.lambda),
                                             r.certificate.margin),
                    at);
        claims.add(g.omega, "full", rho, r.certificate.X);
      } else {
        ADD_FAILURE() << "unknown registry method " << m.name << ": add its independent check";
      }
    }
  }

  // The underlying APIs not reached through the registry.
  const auto lt = cert::LightTouchProblem::from(inst);
  const auto np = cert::NetworkProblem::from(inst);
  auto light = [&](const std::string& name, double omega, double rho, const cert::Certificate& c) {
    const std::string at = where(mc.seed, omega, rho);
    tally.claim(name, against_reported(check_lmi_test(ltd, omega, rho, c.X, c.lambda), c.margin), at);
    claims.add(omega, name, rho, c.X);
  };
  if (small) {
    for (double w : {1.0, uniform(rng, 0.2, 1.0)}) {
      const auto r = cert::smallest_rho(lt, w);  // rho at the certified minimum
      if (r.certified) light("smallest_rho", r.omega, r.rho, r.certificate);
      else ++tally.declined["smallest_rho"];
    }
    const auto bis = cert::largest_omega(lt, rhos[1], {}, 1e-6, cert::Search::Bisection);
    if (bis.certified) light("bisection", bis.omega, bis.rho, bis.certificate);
    else ++tally.declined["bisection"];
    const auto imp = cert::improved_search(lt, 0.05, 0.05);
    if (imp.certified) light("improved_search", imp.omega, imp.grid_rho, imp.certificate);
    else ++tally.declined["improved_search"];
    if (n <= 7) {
      const auto a2 = cert::algorithm2(lt, 0.1, 0.1);
      if (a2.certified) light("algorithm2", a2.omega, a2.rho, a2.certificate);
      else ++tally.declined["algorithm2"];
    }
    // eq:LMI (th:stability) with K = omega (1' (x) I_m) at omega = 1 and theta = theta_hat.
    const double w = 1.0;
    cert::StabilityData sd{ltd.A, ltd.B, w * bbar(Mat::Identity(inst.m, inst.m), inst.N),
                           dyn::theta_hat(inst) * w / dyn::eta(inst, w)};
    const auto br = cert::best_rate(sd);
    if (br.certified) {
      const std::string at = where(mc.seed, w, br.rho);
      const double toe = ltd.theta_hat() * w / ltd.eta(w);
      const double toe_err = theta_rel_error(n, inst.m) + eta_rel_error(ltd.jacobian(w), ltd.eta(w));
      tally.claim("best_rate",
                  against_reported(check_lmi_stability(ltd.A, ltd.BK(w), toe, toe_err, br.rho, br.certificate.X,
                                                       br.certificate.lambda),
                                   br.certificate.margin),
                  at);
      claims.add(w, "best_rate", br.rho, br.certificate.X);
    } else {
      ++tally.declined["best_rate"];
    }
    // th:CL_S_proc (full S-procedure) inside the reduced / full certified region.
    const auto full = cert::largest_omega(lt, rhos[0]);
    if (full.certified) {
      const double ws = 0.9 * full.omega;
      const auto sp = cert::certify_s_procedure(np, ws, rhos[0]);
      if (sp.base.verified) {
        const std::string at = where(mc.seed, ws, rhos[0]);
        tally.claim("s_procedure", check_s_procedure(net, ws, rhos[0], sp.base.X, sp.P, sp.base.lambda), at);
        claims.add(ws, "s_procedure", rhos[0], sp.base.X);
      } else {
        ++tally.declined["s_procedure"];
      }
    }
  }
  {
    const auto rd = cert::reduced_design(np, 0.01, 0.01);
    if (rd.certified) {
      const auto& c = rd.certificate;
      const ReducedVars v{c.chi, c.lambda, c.r1, c.r2, c.t1, c.t2};
      tally.claim("reduced_design", check_reduced(net, rd.omega, rd.rho, v), where(mc.seed, rd.omega, rd.rho));
      claims.add(rd.omega, "reduced_design", rd.rho, c.chi * Mat::Identity(n, n));
    } else {
      ++tally.declined["reduced_design"];
    }
    // The exact design's frequency-bound backing (forced: riccati_max_n = 0), which returns no X.
    cert::ExactSettings es;
    es.riccati_max_n = 0;
    const auto fr = cert::exact_design(inst.A_F, inst.B_F_dense(), static_cast<int>(inst.N), dyn::theta_hat(inst),
                                       [&inst](double w) { return dyn::eta(inst, w); }, rhos[0], es);
    if (fr.verified && fr.omega_certified > 0.0) {
      EXPECT_EQ(fr.backing, cert::Backing::FrequencyBound);
      const auto ric = cert::exact_design(inst.A_F, inst.B_F_dense(), static_cast<int>(inst.N), dyn::theta_hat(inst),
                                          [&inst](double w) { return dyn::eta(inst, w); }, rhos[0]);
      frequency_claim(tally, claims, ltd, fr, ric, rhos[0], where(mc.seed, fr.omega_certified, rhos[0]));
    } else {
      ++tally.declined["exact_frequency"];
    }
  }

  // Check (2): simulate every omega group (largest omega first).
  int simulated = 0;
  for (auto it = claims.groups.rbegin(); it != claims.groups.rend() && simulated < b.max_groups; ++it, ++simulated) {
    const double omega = it->first;
    co::MarketGameOptions opt;
    opt.income_limits = mc.income_limits;
    opt.state_bounds = false;  // x-dependent rows would void Lemma lemma:properties(ii) (docs/soundness.md)
    const auto game = co::make_market_game(inst, omega, opt);
    ClosedLoop cl{&game, ltd.A, ltd.BK(omega), ltd.eta(omega), ltd.ell(omega)};
    tally.add(simulate_claims(cl, it->second, b.random_inits, uniform(rng, 0.1, 2.0), rng),
              where(mc.seed, omega, 0.0));
  }
}

TEST(Soundness, MarketInstances) {
  Timer timer;
  const int count = instance_count(6);
  MarketBudget b;
  if (long_variant()) {
    b.max_n = 30;
    b.full_max_n = 12;
    b.random_inits = 3;
  }
  const auto registry = co::builtin_certificate_methods();
  ASSERT_FALSE(registry.empty()) << "no certificate method compiled in: nothing to test";
  std::mt19937_64 rng(0x5eedC0e0ULL);
  Tally tally;
  for (int i = 0; i < count; ++i) {
    const MarketCase mc = draw_market(rng, b.max_n);
    ++tally.instances;
    run_market_instance(mc, b, registry, rng, tally);
  }
  std::cout << tally.summary("market", timer.seconds()) << std::endl;
  tally.expect_clean(kMarketMinClaims);
}

// ============================================================================================
// Random LTI + quadratic game family
// ============================================================================================

struct RandomCase {
  LightTouchData d;
  std::vector<Vec> xbar;
  std::vector<gne::Box> boxes;
  std::uint64_t seed = 0;
  std::string kind;
};

Mat random_schur(std::mt19937_64& rng, Index n, const std::string& kind) {
  std::normal_distribution<double> nd(0.0, 1.0);
  const double target = uniform(rng, 0.2, 0.9);
  Mat A(n, n);
  if (kind == "symmetric") {
    for (Index i = 0; i < n; ++i)
      for (Index j = 0; j < n; ++j) A(i, j) = nd(rng);
    A = sym(A);
  } else if (kind == "non-normal") {
    A = Mat::Zero(n, n);
    for (Index i = 0; i < n; ++i) {
      A(i, i) = uniform(rng, -1.0, 1.0);
      for (Index j = i + 1; j < n; ++j) A(i, j) = uniform(rng, 0.0, 2.0) * nd(rng);
    }
  } else {
    for (Index i = 0; i < n; ++i)
      for (Index j = 0; j < n; ++j) A(i, j) = nd(rng);
  }
  return A * (target / spectral_radius(A));
}

RandomCase draw_random(std::mt19937_64& rng, std::uint64_t seed) {
  static const char* kinds[] = {"general", "non-normal", "symmetric"};
  std::mt19937_64 r(seed);
  RandomCase rc;
  rc.seed = seed;
  rc.kind = kinds[seed % 3];
  const Index n = uniform_int(r, 2, 7), m = uniform_int(r, 1, 3), N = uniform_int(r, 1, 3);
  std::normal_distribution<double> nd(0.0, 1.0);
  rc.d.A = random_schur(r, n, rc.kind);
  rc.d.B = Mat(n, m);
  for (Index i = 0; i < n; ++i)
    for (Index j = 0; j < m; ++j) rc.d.B(i, j) = nd(r);
  rc.d.N = N;
  rc.d.q = Vec(N);
  for (Index i = 0; i < N; ++i) {
    rc.d.q(i) = uniform(r, 0.02, 0.6);
    rc.d.R.push_back(uniform(r, 0.5, 2.0) * Mat::Identity(m, m));
    Vec xb(n);
    for (Index j = 0; j < n; ++j) xb(j) = 5.0 * nd(r);
    rc.xbar.push_back(xb);
    const bool boxed = uniform(r, 0, 1) < 0.6;
    const double bnd = boxed ? uniform(r, 0.5, 5.0) : std::numeric_limits<double>::infinity();
    rc.boxes.emplace_back(Vec::Constant(m, -bnd), Vec::Constant(m, bnd));
  }
  // eta > 0 on [0, 1]: shrink q until eta(1) > 0 (eta is concave in omega^2 and eta(0) > 0).
  while (!(rc.d.eta(1.0) > 0.05)) rc.d.q *= 0.5;
  (void)rng;
  return rc;
}

gne::QuadraticGame random_game(const RandomCase& rc, const std::vector<Mat>& K) {
  gne::QuadraticGame game(rc.d.A.sparseView(), rc.d.B.sparseView());
  for (Index i = 0; i < rc.d.N; ++i) {
    gne::QuadraticAgent a;
    a.K = K[static_cast<std::size_t>(i)];
    a.Q = gne::Weight::scalar(rc.d.q(i));
    a.xbar = rc.xbar[static_cast<std::size_t>(i)];
    a.R = rc.d.R[static_cast<std::size_t>(i)];
    a.local = rc.boxes[static_cast<std::size_t>(i)];
    game.add_agent(std::move(a));
  }
  return game;
}

/// Instance seeds of the random family: 1000, 1001, ... (count of them). The quick variant adds
/// the hard regime the long run found (non-normal A, rho = sr + 0.01 (1 - sr), omega ~ 0.004 and
/// 0.0015: the Riccati X of rho had a slack below the rounding of forming eq:LMI_test), seeds
/// 1009 and 1033; every non-normal instance is also tried at rho = sr + 0.002 (1 - sr).
std::vector<std::uint64_t> random_seeds(int count) {
  std::vector<std::uint64_t> seeds;
  for (int i = 0; i < count; ++i) seeds.push_back(1000 + static_cast<std::uint64_t>(i));
  if (!long_variant())
    for (std::uint64_t hard : {1009ULL, 1033ULL})
      if (std::find(seeds.begin(), seeds.end(), hard) == seeds.end()) seeds.push_back(hard);
  return seeds;
}

TEST(Soundness, RandomLtiInstances) {
  Timer timer;
  const auto seeds = random_seeds(instance_count(9));
  std::mt19937_64 rng(0xA11CEULL);
  Tally tally;
  for (std::size_t it = 0; it < seeds.size(); ++it) {
    const RandomCase rc = draw_random(rng, seeds[it]);
    ++tally.instances;
    const LightTouchData& d = rc.d;
    const Index n = d.A.rows();
    const double sr = spectral_radius(d.A);
    const double th = d.theta_hat();
    cert::LightTouchProblem lt;
    lt.A = d.A;
    lt.B = d.B;
    lt.N = d.N;
    lt.theta_hat = th;
    lt.eta = [&d](double w) { return d.eta(w); };
    ClaimsByOmega claims;
    auto light = [&](const std::string& name, double omega, double rho, const cert::Certificate& c) {
      tally.claim(name, against_reported(check_lmi_test(d, omega, rho, c.X, c.lambda), c.margin),
                  where(rc.seed, omega, rho) + " (" + rc.kind + ")");
      claims.add(omega, name, rho, c.X);
    };
    std::vector<double> rhos{sr + uniform(rng, 0.05, 0.6) * (1.0 - sr), sr + 0.01 * (1.0 - sr)};
    if (rc.kind == "non-normal") rhos.push_back(sr + 0.002 * (1.0 - sr));
    for (const double rho : rhos) {
      const auto br = cert::largest_omega(lt, rho);
      if (br.certified) light("light_touch", br.omega, rho, br.certificate);
      else ++tally.declined["light_touch"];
      // the exact design (KYP): level set for general A, two-point for symmetric A
      const auto ex = cert::exact_design(d.A, d.B, static_cast<int>(d.N), th, lt.eta, rho);
      if (ex.verified && ex.omega_certified > 0.0) {
        const std::string at = where(rc.seed, ex.omega_certified, rho) + " (" + rc.kind + ")";
        if (ex.backing == cert::Backing::RiccatiLmi) {
          tally.claim("exact", check_lmi_test(d, ex.omega_certified, rho, ex.X, ex.lambda), at);
          claims.add(ex.omega_certified, "exact", rho, ex.X);
        } else {
          tally.claim("exact", check_frequency_condition(d, ex.omega_certified, rho), at);
        }
      } else {
        ++tally.declined["exact"];
      }
      if (rc.kind == "symmetric") {
        cert::ExactSettings es;
        es.riccati_max_n = 0;  // force the frequency-bound backing (no X)
        const auto fr = cert::exact_design(d.A, d.B, static_cast<int>(d.N), th, lt.eta, rho, es);
        if (fr.verified && fr.omega_certified > 0.0)
          frequency_claim(tally, claims, d, fr, ex, rho, where(rc.seed, fr.omega_certified, rho));
        else
          ++tally.declined["exact_frequency"];
      }
    }
    const auto bis = cert::largest_omega(lt, rhos[1], {}, 1e-6, cert::Search::Bisection);
    if (bis.certified) light("bisection", bis.omega, bis.rho, bis.certificate);
    else ++tally.declined["bisection"];
    for (double w : {1.0, uniform(rng, 0.2, 1.0)}) {
      const auto r = cert::smallest_rho(lt, w);
      if (r.certified) light("smallest_rho", r.omega, r.rho, r.certificate);
      else ++tally.declined["smallest_rho"];
    }
    {
      // near the exact boundary: rho_min(1) (1 + 1e-7)
      cert::ExactDesigner ed;
      ed.setup(d.A, d.B, static_cast<int>(d.N), th, lt.eta);
      const auto rm = ed.rho_min(1.0);
      if (rm.rho < 0.98 && !rm.at_spectral_radius) {
        const double rho = rm.rho * (1.0 + 1e-7);
        const auto ex = ed.solve(rho);
        if (ex.verified && ex.backing == cert::Backing::RiccatiLmi) {
          tally.claim("exact", check_lmi_test(d, ex.omega_certified, rho, ex.X, ex.lambda),
                      where(rc.seed, ex.omega_certified, rho) + " (near rho_min)");
          claims.add(ex.omega_certified, "exact", rho, ex.X);
        } else {
          ++tally.declined["exact"];
        }
      }
    }
    if (it % 3 == 0) {
      const auto imp = cert::improved_search(lt, 0.05, 0.05);
      if (imp.certified) light("improved_search", imp.omega, imp.grid_rho, imp.certificate);
      else ++tally.declined["improved_search"];
    }
    // Simulate the light-touch claims, grouped by omega.
    for (auto g = claims.groups.rbegin(); g != claims.groups.rend(); ++g) {
      const double omega = g->first;
      const auto game = random_game(rc, d.gains(omega));
      ClosedLoop cl{&game, d.A, d.BK(omega), d.eta(omega), d.ell(omega)};
      tally.add(simulate_claims(cl, g->second, 2, uniform(rng, 0.1, 3.0), rng), where(rc.seed, omega, 0.0));
    }
    // eq:LMI with a general nonnegative gain K (th:stability), theta = ||dF/dx|| exactly.
    {
      std::vector<Mat> K;
      const Index m = d.B.cols();
      const double kscale = uniform(rng, 0.2, 1.5);
      for (Index i = 0; i < d.N; ++i) {
        Mat Ki(m, m);
        for (Index a = 0; a < m; ++a)
          for (Index c = 0; c < m; ++c) Ki(a, c) = kscale * uniform(rng, 0.0, 1.0);
        K.push_back(Ki);
      }
      const Mat J = game_jacobian(d.B, K, d.q, d.R);
      const double eta = lambda_min(J);
      if (eta > 0.0) {
        Mat Kc(m, m * d.N);
        for (Index i = 0; i < d.N; ++i) Kc.middleCols(i * m, m) = K[static_cast<std::size_t>(i)];
        const double toe = game_theta(d.A, d.B, K, d.q) / eta;
        const double toe_err = theta_rel_error(n, m) + eta_rel_error(J, eta);
        const auto br = cert::best_rate({d.A, d.B, Kc, toe});
        if (br.certified) {
          const Mat BK = d.B * Kc;
          tally.claim("best_rate",
                      against_reported(check_lmi_stability(d.A, BK, toe, toe_err, br.rho, br.certificate.X, br.certificate.lambda),
                                       br.certificate.margin),
                      where(rc.seed, kscale, br.rho) + " (general K)");
          const auto game = random_game(rc, K);
          ClosedLoop cl{&game, d.A, BK, eta, norm2(J)};
          tally.add(simulate_claims(cl, {{"best_rate", br.rho, br.certificate.X}}, 2, uniform(rng, 0.1, 3.0), rng),
                    where(rc.seed, kscale, br.rho));
        } else {
          ++tally.declined["best_rate"];
        }
      }
    }
  }
  std::cout << tally.summary("random LTI", timer.seconds()) << std::endl;
  tally.expect_clean(kRandomMinClaims);
}

// ============================================================================================
// Regression: the exact design's frequency-bound certificate (no X) kept no slack
// ============================================================================================

// Found by this suite: with Backing::FrequencyBound, ExactDesigner certified omega_c at the bare
// root of theta_hat w^2 h_upper = eta(w), so the frequency condition held with a relative margin of
// ~1e-14 — below the accuracy of the floating-point theta_hat and eta(omega) (not part of the
// rigorous bound on h). docs/exact-design.md promises the root of theta_hat w^2 h = (1 -
// certificate_margin) eta(w) for both backings; the fix applies that slack. Checked here on
// symmetric random and market instances with the independent h (dense eigendecomposition).
TEST(Soundness, ExactFrequencyBoundKeepsCertificateMargin) {
  cert::ExactSettings es;
  es.riccati_max_n = 0;  // force Backing::FrequencyBound
  int checked = 0;
  for (std::uint64_t seed = 0; seed < 6; ++seed) {
    std::mt19937_64 rng(seed);
    RandomCase rc = draw_random(rng, 3 * seed + 2);  // kind "symmetric" (seed % 3 == 2)
    ASSERT_EQ(rc.kind, "symmetric");
    const LightTouchData& d = rc.d;
    const double sr = spectral_radius(d.A);
    for (double f : {0.01, 0.3}) {
      const double rho = sr + f * (1.0 - sr);
      const auto r = cert::exact_design(d.A, d.B, static_cast<int>(d.N), d.theta_hat(),
                                        [&d](double w) { return d.eta(w); }, rho, es);
      ASSERT_TRUE(r.verified) << r.message;
      ASSERT_EQ(r.backing, cert::Backing::FrequencyBound);
      if (!(r.omega_certified < 1.0)) continue;  // omega = 1 with slack: no root
      const FrequencyGap g = frequency_gap(d, r.omega_certified, rho);
      // at omega_c the condition holds with the promised slack (up to h_upper / h - 1 and the
      // constants' accuracy), far above the accuracy of the data
      EXPECT_GE(g.relative_gap(), 0.5 * es.certificate_margin) << "seed " << seed << ", rho " << rho;
      EXPECT_GT(g.relative_gap(), 100.0 * g.rel_err);
      EXPECT_TRUE(check_frequency_condition(d, r.omega_certified, rho).holds);
      ++checked;
    }
  }
  EXPECT_GE(checked, 6);
}

// ============================================================================================
// Regression: Riccati certificates whose margin was at the rounding level (long run, open before)
// ============================================================================================

// The long run (COEVO_SOUNDNESS_INSTANCES=60) flagged two Riccati certificates of the exact design:
// random instances 1009 and 1033 (non-normal A, rho = sr + 0.01 (1 - sr), omega ~ 0.004 and
// 0.0015). The X of the DARE at rho satisfied eq:LMI_test with a scaled margin ~3e-13, the size of
// the rounding made when the matrix is formed from (A, X): Release proved them by luck, ASan -O1
// did not. The fix: the library's check bounds that formation error rigorously, and the design
// then takes a better-centred X (the DARE at rho' < rho, slack (rho^2 - rho'^2) X in the state
// block). Rebuilt here as the random family draws them. Measured (Release): the design now
// declines both (neither X is proven with riccati_safety = 1e3 times the rigorous allowances;
// A is not symmetric, so there is no frequency-bound backing): no claim rests on rounding. Should
// a later version claim them, the claim must hold in this suite's check with a margin far above
// the rounding, in every build type.
TEST(Soundness, ExactRiccatiCertificateNearSpectralRadiusIsProvenBeyondRounding) {
  for (std::uint64_t seed : {1009ULL, 1033ULL}) {
    std::mt19937_64 rng(seed);
    const RandomCase rc = draw_random(rng, seed);
    ASSERT_EQ(rc.kind, "non-normal");
    const LightTouchData& d = rc.d;
    const double sr = spectral_radius(d.A);
    const double rho = sr + 0.01 * (1.0 - sr);
    const auto ex = cert::exact_design(d.A, d.B, static_cast<int>(d.N), d.theta_hat(),
                                       [&d](double w) { return d.eta(w); }, rho);
    SCOPED_TRACE("seed " + std::to_string(seed) + ": " + ex.message);
    ASSERT_EQ(ex.status, Status::Solved);
    EXPECT_LT(ex.omega, 0.01);  // the hard regime: tiny omega
    if (!ex.verified) {
      EXPECT_EQ(ex.backing, cert::Backing::None);  // declined: nothing is claimed
      EXPECT_EQ(ex.omega_certified, 0.0);
      continue;
    }
    ASSERT_EQ(ex.backing, cert::Backing::RiccatiLmi);
    EXPECT_LE(ex.riccati_rho, rho);
    EXPECT_GE(ex.omega_certified, ex.omega * (1.0 - 1e-5));
    const LmiCheck c = check_lmi_test(d, ex.omega_certified, rho, ex.X, ex.lambda);
    EXPECT_TRUE(c.holds) << c.detail;
    // Independently of the three tests of `definite`: with Eigen alone, the Jacobi-scaled
    // -eq:LMI_test minus a shift 1e3 times the rounding allowance still factors by LLT.
    const Index n = d.A.rows();
    const double eta = d.eta(ex.omega_certified);
    const Mat M = lmi_test_matrix(d.A, d.B, d.N, ex.X, ex.lambda, d.theta_hat() / eta, ex.omega_certified, rho);
    Vec s(M.rows());
    for (Index i = 0; i < M.rows(); ++i) s(i) = 1.0 / std::sqrt(-M(i, i));
    Mat T = -(s.asDiagonal() * M * s.asDiagonal());
    const double allowance = 1e3 * static_cast<double>(M.rows() * (n + 8)) * kEps;
    T.diagonal().array() -= allowance;
    EXPECT_EQ(Eigen::LLT<Mat>(T).info(), Eigen::Success) << "shift " << allowance;
  }
}

}  // namespace
