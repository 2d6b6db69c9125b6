// SDPA reader/writer: a hand-written file read back to known data, round trips, malformed files.
#include <gtest/gtest.h>

#include <filesystem>
#include <limits>
#include <sstream>
#include <string>

#include "coevo/sdp/sdpa_io.hpp"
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

void expect_parse_error(const std::string& text, const std::string& needle) {
  std::istringstream in(text);
  try {
    (void)coevo::sdp::parse_sdpa(in, "bad");
    ADD_FAILURE() << "no error for:\n" << text;
  } catch (const coevo::parse_error& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos)
        << "message '" << e.what() << "' lacks '" << needle << "'";
  }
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

}  // namespace
