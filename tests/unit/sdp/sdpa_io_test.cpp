// SDPA reader/writer: a hand-written file read back to known data, round trips, malformed files.
#include <gtest/gtest.h>

#include <Eigen/QR>
#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>
#include <string>

#include "coevo/sdp/certificate.hpp"
#include "coevo/sdp/sdpa_io.hpp"
#include "coevo/sdp/solver.hpp"
#include "../../fuzz/solution_problem.hpp"
#include "shared_data.hpp"

namespace {

using coevo::sdp::BlockKind;
using coevo::sdp::Entry;
using coevo::sdp::Problem;

// A file in the SDPLIB dialect: comment lines, braces and commas, '+' signs, an LP block,
// an entry given below the diagonal, and trailing words on the header lines.
const char* kSample =
    "\"a comment\"\n"
    "* another comment\n"
    "2 =mdim\n"
    "2 =nblocks\n"
    "{2, -3}\n"
    "{+1.5, -2.0}\n"
    "0 1 1 2 1.0\n"
    "\n"
    "1 1 1 1 1\n"
    "1 1 2 2 1\n"
    "2 2 3 3 -4.25e-1\n"
    "2 1 2 1 7\n";

TEST(SdpaRead, ParsesTheSdplibDialect) {
  std::istringstream in(kSample);
  const Problem p = coevo::sdp::parse_sdpa(in, "sample");
  ASSERT_EQ(p.num_variables(), 2);
  ASSERT_EQ(p.num_blocks(), 2);
  EXPECT_EQ(p.blocks[0].kind, BlockKind::Dense);
  EXPECT_EQ(p.blocks[0].size, 2);
  EXPECT_EQ(p.blocks[1].kind, BlockKind::Diagonal);
  EXPECT_EQ(p.blocks[1].size, 3);
  EXPECT_EQ(p.c(0), 1.5);
  EXPECT_EQ(p.c(1), -2.0);
  ASSERT_EQ(p.F.size(), 3u);
  EXPECT_EQ(p.F[0], (std::vector<Entry>{{0, 0, 1, 1.0}}));
  EXPECT_EQ(p.F[1], (std::vector<Entry>{{0, 0, 0, 1.0}, {0, 1, 1, 1.0}}));
  EXPECT_EQ(p.F[2], (std::vector<Entry>{{1, 2, 2, -0.425}, {0, 0, 1, 7.0}}));  // (2,1) swapped
}

TEST(SdpaRead, RoundTripIsExact) {
  std::istringstream in(kSample);
  const Problem p = coevo::sdp::parse_sdpa(in);
  std::ostringstream out;
  coevo::sdp::write_sdpa(p, out);
  std::istringstream in2(out.str());
  const Problem q = coevo::sdp::parse_sdpa(in2);
  EXPECT_EQ(q.blocks, p.blocks);
  EXPECT_EQ(q.c, p.c);
  EXPECT_EQ(q.F, p.F);
}

TEST(SdpaRead, RoundTripOfProgrammaticProblemWithAwkwardNumbers) {
  Problem p;
  const auto b0 = p.add_block(BlockKind::Dense, 3);
  const auto b1 = p.add_block(BlockKind::Diagonal, 2);
  const auto i1 = p.add_variable(0.1);
  const auto i2 = p.add_variable(-1.0 / 3.0);
  p.add_entry(0, b0, 2, 0, 1e-300);  // swapped to (0, 2)
  p.add_entry(i1, b0, 1, 1, 3.141592653589793);
  p.add_entry(i2, b1, 1, 1, -2.718281828459045e17);
  p.validate();
  EXPECT_EQ(p.F[0][0].row, 0);
  EXPECT_EQ(p.F[0][0].col, 2);
  std::ostringstream out;
  coevo::sdp::write_sdpa(p, out);
  std::istringstream in(out.str());
  const Problem q = coevo::sdp::parse_sdpa(in);
  EXPECT_EQ(q.blocks, p.blocks);
  EXPECT_EQ(q.c, p.c);
  EXPECT_EQ(q.F, p.F);
}

TEST(SdpaRead, EverySdplibFileRoundTrips) {
  COEVO_REQUIRE_SHARED("sdplib");
  int count = 0;
  for (const auto& f : std::filesystem::directory_iterator(coevo::test::shared_path("sdplib"))) {
    if (f.path().extension() != ".dat-s") continue;
    const Problem p = coevo::sdp::read_sdpa(f.path());
    std::ostringstream out;
    coevo::sdp::write_sdpa(p, out);
    std::istringstream in(out.str());
    const Problem q = coevo::sdp::parse_sdpa(in);
    EXPECT_EQ(q.blocks, p.blocks) << f.path();
    EXPECT_EQ(q.c, p.c) << f.path();
    EXPECT_EQ(q.F, p.F) << f.path();
    ++count;
  }
  EXPECT_GE(count, 14);
}

// `read` (a reader on an istream, source "bad") refuses `text` with a parse_error whose message has `needle`.
template <class Read>
void expect_refused(Read read, const std::string& text, const std::string& needle) {
  std::istringstream in(text);
  try {
    read(in);
    ADD_FAILURE() << "no error for:\n" << text;
  } catch (const coevo::parse_error& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos)
        << "message '" << e.what() << "' lacks '" << needle << "'";
  }
}

void expect_parse_error(const std::string& text, const std::string& needle) {
  expect_refused([](std::istream& in) { (void)coevo::sdp::parse_sdpa(in, "bad"); }, text, needle);
}

TEST(SdpaRead, MalformedFilesNameTheLine) {
  expect_parse_error("", "bad:0: unexpected end of file");
  expect_parse_error("x\n", "bad:1: expected the number of constraint matrices");
  expect_parse_error("1\n0\n", "bad:2: the number of blocks must be >= 1");
  expect_parse_error("1\n2\n2 0\n1\n", "bad:3: block 2 has size 0");
  expect_parse_error("1\n1\n2\nabc\n", "bad:4: expected c_1");
  expect_parse_error("1\n1\n2\n1\n1 1 1\n", "bad:5: expected an entry");
  expect_parse_error("1\n1\n2\n1\n2 1 1 1 1.0\n", "bad:5: matrix number must lie in [0, 1]");
  expect_parse_error("1\n1\n2\n1\n1 2 1 1 1.0\n", "bad:5: block number must lie in [1, 1]");
  expect_parse_error("1\n1\n2\n1\n1 1 3 1 1.0\n", "bad:5: indices (3, 1)");
  expect_parse_error("1\n1\n-2\n1\n1 1 1 2 1.0\n", "bad:5: off-diagonal entry");
  expect_parse_error("1\n1\n2\n1\n1 1 1 1 nan\n", "bad:5: an entry value is not finite");
  expect_parse_error("1\n1\n2\n1\n\n1 1 1 1 1.0x\n", "bad:6: expected an entry value");
}

// Issue 17 item 2. A header line (block sizes, costs) shorter than announced used to be completed
// from the next line: the first entry line became costs. The class: every short header line, with
// entries following or at the end of the file, for several m and nblocks.
TEST(SdpaRead, ShortHeaderLinesAreRefusedNamingTheLine) {
  for (int m = 1; m <= 4; ++m)
    for (int given = 0; given < m; ++given) {
      std::string costs;
      for (int i = 0; i < given; ++i) {
        if (i > 0) costs += ' ';
        costs += std::to_string(i + 1);
        costs += ".5";
      }
      std::string entries;
      for (int i = 1; i <= m; ++i) entries += std::to_string(i) + " 1 1 1 1.0\n";
      // Line 4 holds the costs; with nothing on it the reader must not take line 5 instead.
      const std::string text = std::to_string(m) + "\n1\n2\n" + costs + "\n" + entries;
      if (given == 0) {
        // A blank line is skipped as blank lines are everywhere, so the first entry line is taken
        // as the cost line; F_1 has then lost its only entry and the file is still refused.
        expect_parse_error(text, "constraint 1: expected at least one nonzero entry of F_1, found none");
      } else {
        expect_parse_error(text, "bad:4: expected m = " + std::to_string(m) + " costs c_1..c_m on this line, found " +
                                     std::to_string(given));
      }
      // The same short line at the end of the file.
      if (given > 0)
        expect_parse_error(std::to_string(m) + "\n1\n2\n" + costs + "\n",
                           "bad:4: unexpected end of file, expected c_" + std::to_string(given + 1));
    }
  expect_parse_error("1\n3\n2 2\n1\n1 1 1 1 1\n", "bad:3: expected 3 block sizes on this line, found 2");
  expect_parse_error("1\n3\n2 2\n", "bad:3: unexpected end of file, expected the size of block 3");
  // Extra tokens after the m costs stay allowed (trailing text, as on the m and nblocks lines).
  std::istringstream ok("2\n1\n2\n1 2 extra\n1 1 1 1 1\n2 1 2 2 1\n");
  const Problem p = coevo::sdp::parse_sdpa(ok);
  EXPECT_EQ(p.c(0), 1.0);
  EXPECT_EQ(p.c(1), 2.0);
}

// Issue 17 item 2, second half: a constraint matrix without any nonzero entry (the file lists no
// entry, or only zeros, for some F_i) is refused like CSDP refuses it ("Constraint i is empty"),
// for every position of the empty matrix, with c_i zero or not.
TEST(SdpaRead, EmptyConstraintMatrixIsRefusedNamingIt) {
  for (int empty = 1; empty <= 3; ++empty)
    for (const char* ci : {"0", "2.5"}) {
      std::string costs, entries = "0 1 1 1 1.0\n";
      for (int i = 1; i <= 3; ++i) {
        if (i > 1) costs += ' ';
        costs += i == empty ? ci : "1";
        if (i != empty) entries += std::to_string(i) + " 1 " + std::to_string(i) + " " + std::to_string(i) + " 1.0\n";
      }
      const std::string text = "3\n1\n3\n" + costs + "\n" + entries;
      expect_parse_error(text, "constraint " + std::to_string(empty) + ": expected at least one nonzero entry of F_" +
                                   std::to_string(empty) + ", found none");
      // Only explicit zeros for F_i: still empty.
      expect_parse_error(text + std::to_string(empty) + " 1 2 3 0.0\n",
                         "F_" + std::to_string(empty) + ", found 1 zero entries");
    }
  // F_0 may be empty (a pure feasibility problem with zero right-hand side).
  std::istringstream ok("1\n1\n2\n1\n1 1 1 1 1\n");
  EXPECT_EQ(coevo::sdp::parse_sdpa(ok).F[0].size(), 0u);
}

TEST(SdpaRead, MissingFileIsAParseError) {
  EXPECT_THROW((void)coevo::sdp::read_sdpa("/nonexistent/file.dat-s"), coevo::parse_error);
}

TEST(Problem, ValidateNamesTheBadEntry) {
  Problem p;
  const auto b = p.add_block(BlockKind::Diagonal, 2);
  p.add_variable(1.0);
  EXPECT_THROW(p.add_entry(1, b, 0, 1, 1.0), coevo::invalid_input);  // off-diagonal in LP block
  EXPECT_THROW(p.add_entry(2, b, 0, 0, 1.0), coevo::invalid_input);  // no F_2
  EXPECT_THROW(p.add_entry(1, 1, 0, 0, 1.0), coevo::invalid_input);  // no block 1
  p.F[1].push_back({0, 0, 5, 1.0});
  try {
    p.validate();
    ADD_FAILURE() << "validate accepted an out-of-range entry";
  } catch (const coevo::invalid_input& e) {
    EXPECT_NE(std::string(e.what()).find("F_1 entry (block 0, row 0, col 5)"), std::string::npos)
        << e.what();
  }
  p.F[1].clear();
  p.c(0) = std::numeric_limits<double>::infinity();
  EXPECT_THROW(p.validate(), coevo::invalid_input);
}

// Issue 17 (extreme data, docs/sdp.md "Extreme data"): with m >= 1, a c_i or an entry of any F_i
// whose magnitude exceeds max_abs_value = 1e150 is refused up front, naming the line and saying
// to rescale; 1e150 itself, and any magnitude when m = 0, are accepted.
TEST(SdpaRead, ValuesAboveTheMagnitudeLimitAreRefusedNamingTheLine) {
  const std::string head = "1\n1\n-4\n";
  const std::string f1 = "1 1 1 1 1\n1 1 2 2 1\n1 1 3 3 1\n1 1 4 4 1\n";
  // F_0 entry, both signs, several magnitudes above the limit
  for (const char* v : {"-1e+300", "1e300", "1.0000001e150", "-1.7e308"})
    expect_parse_error(head + "1\n0 1 1 1 1\n0 1 4 4 " + v + "\n" + f1,
                       std::string("bad:6: entry value ") + v + " of F_0: |value| above 1e+150");
  // an entry of F_1, and a cost
  expect_parse_error(head + "1\n1 1 1 1 1\n1 1 2 2 2e200\n", "bad:6: entry value 2e200 of F_1");
  expect_parse_error(head + "-3e151\n" + f1, "bad:4: c_1 = -3e151: |value| above 1e+150");
  expect_parse_error(head + "1\n" + f1 + "0 1 2 2 1e160\n", "rescale the problem");
  // at the limit: read
  std::istringstream at(head + "1e150\n0 1 4 4 -1e150\n" + f1);
  EXPECT_EQ(coevo::sdp::parse_sdpa(at).c(0), 1e150);
  // m = 0: exempt (decided exactly by eigenvalues, SdpExact below)
  std::istringstream m0("0\n1\n-4\n0 1 1 1 -1\n0 1 4 4 -1e+300\n");
  EXPECT_EQ(coevo::sdp::parse_sdpa(m0).F[0].size(), 2u);
}

TEST(Problem, ValidateRefusesValuesAboveTheMagnitudeLimit) {
  const auto message = [](const Problem& p) {
    try {
      p.validate();
    } catch (const coevo::invalid_input& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  Problem p;
  const auto b = p.add_block(BlockKind::Dense, 3);
  const auto i = p.add_variable(1.0);
  p.add_entry(i, b, 0, 0, 1.0);
  p.add_entry(0, b, 1, 2, -2.5e150);
  EXPECT_NE(message(p).find("F_0 entry (block 0, row 1, col 2) = -2.5e+150: |value| above 1e+150"), std::string::npos)
      << message(p);
  p.F[0].back().value = -coevo::sdp::max_abs_value;
  EXPECT_EQ(message(p), "(accepted)");
  p.c(0) = std::nextafter(1e150, 2e150);
  EXPECT_NE(message(p).find("c_1 = "), std::string::npos) << message(p);
  EXPECT_NE(message(p).find("rescale"), std::string::npos) << message(p);
  p.c(0) = 1.0;
  p.F[1].back().value = -1e200;
  EXPECT_NE(message(p).find("F_1 entry (block 0, row 0, col 0) = -1e+200"), std::string::npos) << message(p);
  // m = 0: any finite magnitude
  Problem q;
  q.add_block(BlockKind::Diagonal, 2);
  q.add_entry(0, 0, 1, 1, -1.7e308);
  EXPECT_EQ(message(q), "(accepted)");
}

// A random orthogonal n x n matrix (QR of a seeded random matrix).
coevo::Mat random_orthogonal(int n, unsigned seed) {
  std::srand(seed);
  const coevo::Mat A = coevo::Mat::Random(n, n);
  return Eigen::HouseholderQR<coevo::Mat>(A).householderQ();
}

// m = 0 (docs/sdp.md "Extreme data"): feasible iff -F_0 ⪰ 0, then optimal with value 0 and Y = 0,
// else a Farkas certificate. The truth is planted: F_0 = -Q diag(d) Q' with known signs of d (and
// LP blocks with known signs), at magnitudes from 1e-300 to 1e300; the answer is checked by
// check_solution / check_primal_infeasibility, which recompute it from the data.
TEST(SdpExact, NoVariablesIsDecidedExactlyAtAnyMagnitude) {
  int cases = 0;
  for (double scale : {1e-300, 1e-20, 1.0, 1e20, 1e150, 1e300})
    for (int sign_case = 0; sign_case < 4; ++sign_case) {
      // sign_case 0: -F_0 ⪰ 0 (a zero eigenvalue included); 1: one dense eigenvalue -1e-6 (relative);
      // 2: a negative LP entry; 3: the LP file of the issue, F_0 = diag(-1, 0, 0, -1e300) scaled.
      Problem p;
      const auto lp = p.add_block(BlockKind::Diagonal, 4);
      const auto dense = p.add_block(BlockKind::Dense, 4);
      const double d_lp[4] = {1.0, 0.0, sign_case == 2 ? -1e-3 : 0.5, sign_case == 3 ? 1e-300 / scale : 2.0};
      for (int j = 0; j < 4; ++j)
        if (d_lp[j] != 0.0) p.add_entry(0, lp, j, j, -scale * d_lp[j]);
      const coevo::Vec d = (coevo::Vec(4) << 3.0, 1.0, 0.0, sign_case == 1 ? -1e-6 : 0.25).finished();
      const coevo::Mat Q = random_orthogonal(4, 7u + static_cast<unsigned>(sign_case));
      const coevo::Mat F0 = -scale * Q * d.asDiagonal() * Q.transpose();
      for (int r = 0; r < 4; ++r)
        for (int c = r; c < 4; ++c) p.add_entry(0, dense, r, c, F0(r, c));
      const bool feasible = sign_case == 0 || sign_case == 3;
      const auto res = coevo::sdp::solve(p, coevo::sdp::Settings{});
      const std::string what = "scale " + std::to_string(scale) + " case " + std::to_string(sign_case) + ": " + res.message;
      EXPECT_EQ(res.info.iterations, 0) << what;
      if (feasible) {
        ASSERT_EQ(res.status, coevo::Status::Solved) << what;
        const auto chk = coevo::sdp::check_solution(p, res.x, res.Y, &res.X);
        EXPECT_EQ(chk.primal_objective, 0.0) << what;
        EXPECT_EQ(chk.dual_objective, 0.0) << what;
        EXPECT_GE(chk.lambda_min_X[0], 0.0) << what;  // the LP block exactly
        EXPECT_GE(chk.lambda_min_X[1], -1e-14 * scale) << what;
        EXPECT_EQ(chk.slack_residual, 0.0) << what;
      } else {
        ASSERT_EQ(res.status, coevo::Status::PrimalInfeasible) << what;
        const auto chk = coevo::sdp::check_primal_infeasibility(p, res.certificate_Y);
        EXPECT_GT(chk.f0_dot_y, 0.0) << what;
        // Y = v v' / f is rank one and ⪰ 0 by construction; the checker's eigensolver sees it up to its
        // rounding n u ||Y||_F (the rule of SolutionCheck::Y_psd_within_rounding), here normalised by <F_0, Y>
        double y_norm = 0.0;
        for (const auto& B : res.certificate_Y.blocks) y_norm = std::hypot(y_norm, B.stableNorm());
        EXPECT_GE(chk.lambda_min, -4 * 1.2e-16 * y_norm / chk.f0_dot_y) << what;
        if (sign_case == 2) {
          EXPECT_TRUE(chk.valid(0.0)) << what;  // an LP block: exact
        }
        // Y = v v' / f with f = v'F_0 v computed from X = -F_0: <F_0, Y> = 1 up to the rounding of the
        // two sums, about n^2 u ||F_0||_F / |lambda| (1e-10 at the relative eigenvalue -1e-6)
        const double f0_norm = F0.stableNorm() + scale * coevo::Vec(Eigen::Map<const coevo::Vec>(d_lp, 4)).stableNorm();
        const double lambda = sign_case == 1 ? 1e-6 * scale : 1e-3 * scale;
        EXPECT_NEAR(chk.f0_dot_y, 1.0, 16 * 1.2e-16 * f0_norm / lambda) << what;
      }
      ++cases;
    }
  EXPECT_EQ(cases, 24);
}

// The issue's two files through the reader: m = 1 with -1e300 is refused (above), the m = 0 one
// with F_0 = diag(-1, 0, 0, -1e300) is feasible with value 0, and the corpus file lp_only_m0
// (F_0 = diag(1, 0, 0, -1e300): -F_0 has the entry -1) is primal infeasible.
TEST(SdpExact, IssueFilesWithoutVariables) {
  std::istringstream feasible("0\n1\n-4\n\n0 1 1 1 -1\n0 1 4 4 -1e+300\n");
  const Problem p = coevo::sdp::parse_sdpa(feasible);
  const auto r = coevo::sdp::solve(p, coevo::sdp::Settings{});
  ASSERT_EQ(r.status, coevo::Status::Solved) << r.message;
  EXPECT_EQ(r.info.primal_objective, 0.0);
  EXPECT_EQ(r.info.dual_objective, 0.0);
  EXPECT_GE(coevo::sdp::check_solution(p, r.x, r.Y).min_lambda_X, 0.0);
  std::istringstream infeasible("0\n1\n-4\n\n0 1 1 1 1\n0 1 4 4 -1e+300\n");
  const Problem q = coevo::sdp::parse_sdpa(infeasible);
  const auto s = coevo::sdp::solve(q, coevo::sdp::Settings{});
  ASSERT_EQ(s.status, coevo::Status::PrimalInfeasible) << s.message;
  EXPECT_TRUE(coevo::sdp::check_primal_infeasibility(q, s.certificate_Y).valid(1e-12));
  EXPECT_EQ(s.certificate_Y.blocks[0](0, 0), 1.0);  // Y = e_1 e_1' / F_0(1, 1)
}

TEST(Problem, MagnitudeRangeNamesTheExtremes) {
  std::istringstream in("1\n1\n-4\n2.5\n0 1 1 1 1\n0 1 4 4 -1e+30\n1 1 1 1 1\n1 1 2 2 1e-3\n1 1 3 3 0\n");
  const auto r = coevo::sdp::magnitude_range(coevo::sdp::parse_sdpa(in));
  EXPECT_EQ(r.largest, 1e30);
  EXPECT_EQ(r.largest_at, "F_0 (block 1, row 4, col 4)");
  EXPECT_EQ(r.smallest, 1e-3);
  EXPECT_EQ(r.smallest_at, "F_1 (block 1, row 2, col 2)");
  EXPECT_DOUBLE_EQ(r.spread(), 1e33);
}

// Issue 17 (edge sweep): line ends and tokens. CR-only and CRLF line ends and a leading UTF-8
// byte-order mark read as the plain file does; a sixth field on an entry line, a hexadecimal float
// (strtod reads "0x1p3" as 8), "inf"/"nan", and a NUL byte inside a token are refused naming the
// line (the NUL quoted as \x00, since what() would end at it).
TEST(SdpaRead, LineEndsAndByteOrderMarkReadAsThePlainFile) {
  const std::string plain = "\"c\"\n2\n2\n2 -1\n1 -1\n0 1 1 2 1\n1 1 1 1 1\n1 1 2 2 1\n2 2 1 1 1\n";
  std::istringstream a(plain);
  const Problem ref = coevo::sdp::parse_sdpa(a);
  auto replace_all = [](std::string s, const std::string& from, const std::string& to) {
    for (std::size_t pos = 0; (pos = s.find(from, pos)) != std::string::npos; pos += to.size()) s.replace(pos, from.size(), to);
    return s;
  };
  for (const std::string& text : {replace_all(plain, "\n", "\r\n"), replace_all(plain, "\n", "\r"),
                                  "\xEF\xBB\xBF" + plain, "\xEF\xBB\xBF" + replace_all(plain, "\n", "\r\n")}) {
    std::istringstream in(text);
    const Problem p = coevo::sdp::parse_sdpa(in);
    EXPECT_EQ(p.blocks, ref.blocks);
    EXPECT_EQ(p.c, ref.c);
    EXPECT_EQ(p.F, ref.F);
  }
  // line numbers count CR-only lines as lines
  expect_parse_error("1\r1\r2\r1\r1 1 1 1 x\r", "bad:5: expected an entry value");
  // a BOM later in the file is not skipped
  expect_parse_error("1\n\xEF\xBB\xBF" "1\n2\n1\n1 1 1 1 1\n", "bad:2: expected the number of blocks");
}

TEST(SdpaRead, TokensMustBeDecimalNumbersAndEntriesHaveFiveFields) {
  const std::string head = "1\n1\n2\n1\n";
  expect_parse_error(head + "1 1 1 1 1 7\n", "bad:5: expected an entry 'matno blkno i j value', found 6 field(s)");
  expect_parse_error(head + "1 1 1 1 0x1p3\n", "bad:5: expected an entry value (a decimal number), found '0x1p3'");
  expect_parse_error(head + "1 1 1 1 1.5D+00\n", "bad:5: expected an entry value (a decimal number)");
  expect_parse_error(head + "1 1 1 1 inf\n", "bad:5: an entry value is not finite: 'inf'");
  expect_parse_error(head + "1 1 1 1 -NaN\n", "bad:5: an entry value is not finite");
  expect_parse_error(head + "1 1 1 1 1e\n", "bad:5: expected an entry value (a decimal number)");
  expect_parse_error(head + "1 1 1 1 1" + std::string(1, '\0') + "\n", "found '1\\x00'");
  expect_parse_error("1" + std::string(1, '\0') + "\n1\n2\n1\n1 1 1 1 1\n", "bad:1: expected the number of constraint matrices m (an integer), found '1\\x00'");
  // decimal forms that are numbers
  std::istringstream ok(head + "1 1 1 1 +.5e+1\n1 1 2 2 -5.\n0 1 1 2 1E-3\n");
  const Problem p = coevo::sdp::parse_sdpa(ok);
  EXPECT_EQ(p.F[1][0].value, 5.0);
  EXPECT_EQ(p.F[1][1].value, -5.0);
  EXPECT_EQ(p.F[0][0].value, 1e-3);
}

// Solution files in CSDP's layout (parse_solution, coevo-sdp --check-solution): what
// write_solution writes is read back exactly, a file as CSDP writes it (18 digits, trailing
// blanks) is read, and every malformed class is refused naming the line.
using coevo::fuzz::solution_problem;  // (tests/fuzz/solution_problem.hpp: the fuzz target's problem)

TEST(SolutionRead, WriteSolutionReadsBackExactly) {
  const Problem p = solution_problem();
  Eigen::VectorXd x(2);
  x << 1.0 / 3.0, -2.718281828459045e11;
  auto X = coevo::sdp::primal_slack(p, x);
  auto Y = coevo::sdp::BlockMatrix::zeros(p.blocks);
  Y.blocks[0] << 0.5, 1e-300, -0.1, 1e-300, 2.0, 0.0, -0.1, 0.0, 3.0;
  Y.blocks[1] << 0.0, 7.25;
  std::ostringstream out;
  coevo::sdp::write_solution(p, x, X, Y, out);
  std::istringstream in(out.str());
  const auto sol = coevo::sdp::parse_solution(p, in, "sol");
  EXPECT_EQ(sol.x, x);
  for (std::size_t k = 0; k < p.blocks.size(); ++k) {
    EXPECT_EQ(sol.X.blocks[k], X.blocks[k]) << "block " << k;
    EXPECT_EQ(sol.Y.blocks[k], Y.blocks[k]) << "block " << k;
  }
}

TEST(SolutionRead, ReadsCsdpsLayout) {
  const Problem p = solution_problem();
  // CSDP writes x with %.18e and a trailing blank, then "1 ..." (its Z) and "2 ..." (its X)
  std::istringstream in(
      "1.000000000000000000e+00 -2.500000000000000000e-01 \n"
      "1 1 1 1 1.000000000000000000e+00 \n"
      "1 1 2 1 -1.000000000000000000e+00 \n"
      "1 2 2 2 2.500000000000000000e-01 \n"
      "2 1 3 3 4.000000000000000000e+00 \n"
      "2 2 1 1 5.000000000000000000e-01 \n");
  const auto sol = coevo::sdp::parse_solution(p, in, "csdp");
  EXPECT_EQ(sol.x(0), 1.0);
  EXPECT_EQ(sol.x(1), -0.25);
  EXPECT_EQ(sol.X.blocks[0](0, 1), -1.0);  // given below the diagonal: both triangles
  EXPECT_EQ(sol.X.blocks[0](1, 0), -1.0);
  EXPECT_EQ(sol.X.blocks[1](1, 0), 0.25);
  EXPECT_EQ(sol.Y.blocks[0](2, 2), 4.0);
  EXPECT_EQ(sol.Y.blocks[1](0, 0), 0.5);
  EXPECT_EQ(sol.Y.blocks[0](0, 0), 0.0);  // absent: zero
  EXPECT_TRUE(sol.has_X);
  std::istringstream y_only("1 2\n2 1 1 1 1\n");
  EXPECT_FALSE(coevo::sdp::parse_solution(p, y_only, "y only").has_X);
}

void expect_solution_error(const std::string& text, const std::string& needle) {
  const Problem p = solution_problem();
  expect_refused([&p](std::istream& in) { (void)coevo::sdp::parse_solution(p, in, "bad"); }, text, needle);
}

TEST(SolutionRead, MalformedSolutionsNameTheLine) {
  expect_solution_error("", "bad:0: unexpected end of file, expected x_1 .. x_2 on one line");
  expect_solution_error("1\n2\n", "bad:1: expected the m = 2 entries of x on this line, found 1");
  expect_solution_error("1 2 3\n", "bad:1: expected the m = 2 entries of x on this line, found 3");
  expect_solution_error("1 nan\n", "bad:1: x_2 is not finite");
  expect_solution_error("1 1e100\n1 1 1 1 1e151\n", "bad:2: entry value 1e151: |value| above 1e+150");
  expect_solution_error("1 1e151\n", "bad:1: x_2 = 1e151: |value| above 1e+150");
  const std::string x = "1 2\n";
  expect_solution_error(x + "1 1 1 1\n", "bad:2: expected an entry 'matrix block i j value'");
  expect_solution_error(x + "1 1 1 1 1 1\n", "found 6 field(s)");
  expect_solution_error(x + "3 1 1 1 1\n", "bad:2: matrix number must be 1 (X) or 2 (Y), found 3");
  expect_solution_error(x + "0 1 1 1 1\n", "matrix number must be 1 (X) or 2 (Y), found 0");
  expect_solution_error(x + "1 3 1 1 1\n", "bad:2: block number must lie in [1, 2], found 3");
  expect_solution_error(x + "2 1 4 1 1\n", "bad:2: indices (4, 1) must lie in [1, 3] for block 1");
  expect_solution_error(x + "2 2 1 2 1\n", "bad:2: off-diagonal entry (1, 2) in diagonal (LP) block 2");
  expect_solution_error(x + "2 1 1 2 1\n\n2 1 2 1 1\n", "bad:4: entry (1, 2) of Y block 1 is given twice (on this line and an earlier one)");
  expect_solution_error(x + "2 1 1 1 0x1p3\n", "bad:2: expected an entry value (a decimal number), found '0x1p3'");
  expect_solution_error(x + "2 1 1 1 1" + std::string(1, '\0') + "\n", "found '1\\x00'");
  // X and Y at the same position are two entries
  std::istringstream ok(x + "1 1 1 1 1\n2 1 1 1 2\n");
  const auto sol = coevo::sdp::parse_solution(solution_problem(), ok, "ok");
  EXPECT_EQ(sol.X.blocks[0](0, 0), 1.0);
  EXPECT_EQ(sol.Y.blocks[0](0, 0), 2.0);
}

// tolerance_merit is the class rule of the solver's own pairs (detail::checked_tolerance_merit):
// on the closed-form optimum of min x s.t. [[x, -1], [-1, x]] ⪰ 0 (x* = 1, Y* = 1/2 ones) it is 0,
// it scales with the perturbation, and a non-finite number gives +inf.
TEST(SolutionRead, ToleranceMeritClassesThePairLikeTheSolver) {
  Problem p;
  const auto b = p.add_block(BlockKind::Dense, 2);
  const auto i = p.add_variable(1.0);
  p.add_entry(i, b, 0, 0, 1.0);
  p.add_entry(i, b, 1, 1, 1.0);
  p.add_entry(0, b, 0, 1, 1.0);
  Eigen::VectorXd x(1);
  x << 1.0;
  auto Y = coevo::sdp::BlockMatrix::zeros(p.blocks);
  Y.blocks[0].setConstant(0.5);
  EXPECT_EQ(coevo::sdp::tolerance_merit(coevo::sdp::check_solution(p, x, Y), 1e-8, 1e-8), 0.0);
  x << 1.0 + 3e-7;  // X stays ⪰ 0, Y feasible: only the relative gap (x - 1) / (1 + x + 1) ~ 1e-7 counts
  const double rel_gap = (x(0) - 1.0) / (2.0 + x(0));
  const auto chk = coevo::sdp::check_solution(p, x, Y);
  EXPECT_NEAR(coevo::sdp::tolerance_merit(chk, 1e-8, 1e-8), rel_gap / 1e-8, 1e-7);
  EXPECT_NEAR(coevo::sdp::tolerance_merit(chk, 1e-8, 1e-6), rel_gap / 1e-6, 1e-9);
  EXPECT_GT(coevo::sdp::tolerance_merit(chk, 1e-8, 1e-8), 9.99);
  auto bad = chk;
  bad.dual_equation_residual = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(coevo::sdp::tolerance_merit(bad, 1e-8, 1e-8), std::numeric_limits<double>::infinity());
}

}  // namespace
