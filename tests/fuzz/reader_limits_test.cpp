// The readers' in-memory entry points (used by the fuzz targets) and their limits on hostile
// input: every case is a coevo::parse_error whose message names the line or field, never an
// attempt to allocate what the header claims, an overflow or a silently changed value.
#include <gtest/gtest.h>

#include <filesystem>
#include <iterator>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "coevo/core/errors.hpp"
#include "coevo/dynamics/instance_io.hpp"
#include "coevo/gne/file_game.hpp"
#include "coevo/problem/io.hpp"
#include "coevo/sdp/sdpa_io.hpp"
#include "solution_problem.hpp"

namespace {

namespace dyn = coevo::dynamics;
namespace fs = std::filesystem;

template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const coevo::parse_error& e) {
    return e.what();
  }
  return "no parse_error";
}

std::string sdpa_error(const std::string& text) {
  return error_of([&] {
    std::istringstream in(text);
    (void)coevo::sdp::parse_sdpa(in, "h");
  });
}
std::string edge_error(const std::string& text) {
  return error_of([&] {
    std::istringstream in(text);
    (void)dyn::parse_edge_list(in, "g");
  });
}
std::string mtx_error(const std::string& text) {
  return error_of([&] {
    std::istringstream in(text);
    (void)dyn::parse_matrix_market(in, "M");
  });
}

#define EXPECT_HAS(msg, needle) EXPECT_NE((msg).find(needle), std::string::npos) << (msg)

TEST(SdpaLimits, HugeMWithoutDataIsAnErrorAtTheLineOfTheMissingC) {
  // m = 10^15 used to be allocated (c and F_1..F_m) before a single c_i was read.
  EXPECT_HAS(sdpa_error("1000000000000000\n1\n2\n1 2\n"), "h:4: unexpected end of file, expected c_3");
}

TEST(SdpaLimits, BlockSizesBeyondTheLimitsAndLongMinAreRefused) {
  EXPECT_HAS(sdpa_error("1\n1\n65537\n1\n"), "h:3: block 1 has size 65537, above the limit 65536 for a dense block");
  EXPECT_HAS(sdpa_error("1\n2\n2 -67108865\n1\n"), "h:3: block 2 has size -67108865");
  // -LONG_MIN would overflow.
  EXPECT_HAS(sdpa_error("1\n1\n-9223372036854775808\n1\n"), "for a diagonal (LP) block");
  // At the limits the header is accepted.
  std::istringstream in("0\n2\n65536 -67108864\n\n0 2 67108864 67108864 1\n");
  const auto p = coevo::sdp::parse_sdpa(in);
  EXPECT_EQ(p.blocks[0].size, 65536);
  EXPECT_EQ(p.blocks[1].size, 67108864);
}

TEST(EdgeListParse, StrictTokens) {
  std::istringstream in("# c\n0 1\n1 2 0.5 % w\n\n3 2\n");
  const auto e = dyn::parse_edge_list(in);
  ASSERT_EQ(e.size(), 3u);
  EXPECT_EQ(e[1].i, 1);
  EXPECT_EQ(e[1].j, 2);
  EXPECT_EQ(e[1].w, 0.5);
  EXPECT_EQ(e[2].w, 1.0);
  // These were accepted before, with another meaning than the text's.
  EXPECT_HAS(edge_error("0 1 1e\n"), "g:1: expected a number as the weight, got '1e'");   // was weight 1
  EXPECT_HAS(edge_error("1 2.5\n"), "g:1: expected two integer node ids");                // was 1 2 w=0.5
  EXPECT_HAS(edge_error("0 1 2 3\n"), "g:1: expected 'i j' or 'i j w', found 4 field(s)");
  EXPECT_HAS(edge_error("0 99999999999999999999\n"), "g:1: expected two integer node ids");
  EXPECT_HAS(edge_error("0 -1\n"), "g:1: node ids must be >= 0");
  EXPECT_HAS(edge_error("0 1 inf\n"), "g:1: weight must be finite and > 0");
}

// Line ends and the byte-order mark follow coevo::read_text_line, as in the SDPA reader: a file
// written with CR-only or CRLF line ends, or with a leading UTF-8 BOM, reads as the plain file.
TEST(EdgeListParse, LineEndsAndByteOrderMarkReadAsThePlainFile) {
  const std::string plain = "# g\n0 1\n1 2 0.5\n2 3\n";
  auto edges_of = [](const std::string& text) {
    std::istringstream in(text);
    return dyn::parse_edge_list(in, "g");
  };
  const auto ref = edges_of(plain);
  ASSERT_EQ(ref.size(), 3u);
  for (const std::string& text : {std::string("# g\r0 1\r1 2 0.5\r2 3\r"), std::string("# g\r\n0 1\r\n1 2 0.5\r\n2 3"),
                                  std::string("\xEF\xBB\xBF") + plain}) {
    const auto e = edges_of(text);
    ASSERT_EQ(e.size(), ref.size());
    for (std::size_t k = 0; k < e.size(); ++k) {
      EXPECT_EQ(e[k].i, ref[k].i);
      EXPECT_EQ(e[k].j, ref[k].j);
      EXPECT_EQ(e[k].w, ref[k].w);
    }
  }
  // a CR line end names the right line; a BOM further on is not skipped
  EXPECT_HAS(edge_error("0 1\r1 x\r"), "g:2: expected two integer node ids");
  EXPECT_HAS(edge_error("0 1\n\xEF\xBB\xBF" "1 2\n"), "g:2: expected two integer node ids");
}

TEST(EdgeListParse, NodeIdsAboveTheLimitAreRefused) {
  EXPECT_HAS(edge_error("0 1\n16777216 0\n"), "g:2: node id 16777216 is above the limit");
  std::istringstream in("16777215 0\n");
  EXPECT_EQ(dyn::parse_edge_list(in).at(0).i, dyn::max_dimension - 1);
}

TEST(MatrixMarketParse, SizesAboveTheLimitAreRefusedBeforeAllocation) {
  EXPECT_HAS(mtx_error("%%MatrixMarket matrix coordinate real general\n3 5000000000 0\n"),
             "M:2: size 3 x 5000000000 is above the limit");
  EXPECT_HAS(mtx_error("%%MatrixMarket matrix array real general\n%c\n16777217 1\n"), "M:3: size 16777217 x 1");
  std::istringstream in("%%MatrixMarket matrix coordinate real general\n2 3 1\n2 3 -1.5\n");
  const coevo::SpMat M = dyn::parse_matrix_market(in);
  EXPECT_EQ(M.rows(), 2);
  EXPECT_EQ(M.cols(), 3);
  EXPECT_EQ(M.coeff(1, 2), -1.5);
}

// Found by fuzz_instance (regressions/instance/mtx-symmetric-nonsquare-setfromtriplets-oob): a
// "symmetric" 4 x 3 matrix mirrored entry (4, 3) to (3, 4), outside the matrix, which Eigen's
// setFromTriplets writes out of bounds (an assertion with assertions on, memory corruption without).
TEST(MatrixMarketParse, SymmetricMustBeSquareLowerTriangleAndEntriesUnique) {
  EXPECT_HAS(mtx_error("%%MatrixMarket matrix coordinate real symmetric\n4 3 1\n4 3 1\n"),
             "M:2: a symmetric matrix must be square, got 4 x 3");
  EXPECT_HAS(mtx_error("%%MatrixMarket matrix array real symmetric\n2 3\n1\n"), "must be square");
  // The upper triangle of a symmetric file was mirrored too, so (1, 2) and (2, 1) added up.
  EXPECT_HAS(mtx_error("%%MatrixMarket matrix coordinate real symmetric\n2 2 2\n2 1 1\n1 2 1\n"),
             "M:4: entry (1, 2) lies above the diagonal of a symmetric matrix");
  // Repeated entries were summed silently.
  EXPECT_HAS(mtx_error("%%MatrixMarket matrix coordinate real general\n2 2 3\n1 2 1\n2 2 5\n1 2 1\n"),
             "M:5: entry (1, 2) was already given on line 3");
  EXPECT_HAS(mtx_error("%%MatrixMarket matrix coordinate real general\n2 2 1\n1 2 1.5x\n"),
             "M:3: unexpected 'x' after the entry");
  EXPECT_HAS(mtx_error("%%MatrixMarket matrix array real general\n1 1\n1 2\n"), "M:3: unexpected '2'");
  std::istringstream in("%%MatrixMarket matrix coordinate real symmetric\n2 2 2\n2 1 -3\n2 2 4\n");
  const coevo::Mat S(dyn::parse_matrix_market(in));
  EXPECT_EQ(S(0, 1), -3.0);
  EXPECT_EQ(S(1, 0), -3.0);
  EXPECT_EQ(S(1, 1), 4.0);
  EXPECT_EQ(S(0, 0), 0.0);
}

const char* kInline = R"({"N": 2, "m": 1, "nF": 4, "alpha": 0.75,
 "edges": [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2]], "W_FI": [[12], [0], [0], [1.2]],
 "r": [1.5, 1.2], "q": [0.01, 0.05], "p": [400, 800], "upsilon": [2, 2], "varrho": [0.05, 0.05],
 "iota": [1000], "xbar": [100, 200], "xmax": 300})";

TEST(InstanceParse, FromMemoryEqualsFromFile) {
  const auto dir = fs::temp_directory_path() / "coevo_reader_limits_test";
  fs::create_directories(dir);
  std::ofstream(dir / "instance.json") << kInline;
  const auto a = dyn::read_instance(dir.string());
  const auto b = dyn::parse_instance(kInline, "mem");
  EXPECT_EQ(a.N, b.N);
  EXPECT_EQ(a.n_F, b.n_F);
  EXPECT_EQ(a.edges, b.edges);
  EXPECT_EQ(a.tau, b.tau);
  EXPECT_EQ(coevo::Mat(a.A_F), coevo::Mat(b.A_F));
  EXPECT_EQ(coevo::Mat(a.B_F), coevo::Mat(b.B_F));
  EXPECT_EQ(a.xbar, b.xbar);
  EXPECT_EQ(a.budget, b.budget);
  // File-valued fields: resolved against base_dir, refused without one.
  std::ofstream(dir / "g.txt") << "0 1\n1 2\n2 3\n3 0\n0 2\n";
  std::string with_file = kInline;
  const std::string inline_edges = "[[0, 1], [1, 2], [2, 3], [3, 0], [0, 2]]";
  with_file.replace(with_file.find(inline_edges), inline_edges.size(), "\"g.txt\"");
  // (edges read from a file are stored as (min, max), inline ones as written)
  const std::vector<std::pair<coevo::Index, coevo::Index>> from_file{{0, 1}, {1, 2}, {2, 3}, {0, 3}, {0, 2}};
  EXPECT_EQ(dyn::parse_instance(with_file, "mem", dir.string()).edges, from_file);
  EXPECT_HAS(error_of([&] { (void)dyn::parse_instance(with_file, "mem"); }),
             "mem: field 'edges': names the file 'g.txt', but this instance was parsed from memory");
  fs::remove_all(dir);
}

TEST(InstanceParse, HostileSizesAndNumbersAreClearErrors) {
  auto with = [](const std::string& from, const std::string& to) {
    std::string s = kInline;
    s.replace(s.find(from), from.size(), to);
    return error_of([&] { (void)dyn::parse_instance(s, "mem"); });
  };
  EXPECT_HAS(with("\"nF\": 4", "\"nF\": 100000000000"), "mem: field 'nF': 100000000000 is above the limit");
  EXPECT_HAS(with("\"N\": 2, \"m\": 1, \"nF\": 4", "\"N\": 65536, \"m\": 1, \"nF\": 16777216"),
             "mem: field 'nF': N x nF = 65536 x 16777216 dense targets exceed the limit");
  // A number that overflows a double is nlohmann's out_of_range, not its parse_error.
  EXPECT_HAS(with("\"alpha\": 0.75", "\"alpha\": 1e999"), "mem: not valid JSON");
  EXPECT_HAS(error_of([] { (void)dyn::parse_instance("{\"N\": ", "mem"); }), "mem: not valid JSON");
}

}  // namespace

namespace {

// The seed corpus is meaningful: every file named bad_* is refused with a clear error, every
// other file is accepted (so the fuzzers start from inputs that reach the whole reader).
TEST(SeedCorpus, GoodFilesParseAndBadFilesAreClearErrors) {
  const fs::path root = COEVO_FUZZ_CORPUS_DIR;
  const coevo::sdp::Problem solution = coevo::fuzz::solution_problem();  // the problem of fuzz_solution
  int good = 0, bad = 0;
  for (const auto& f : fs::recursive_directory_iterator(root)) {
    if (!f.is_regular_file()) continue;
    const std::string target = f.path().parent_path().filename().string();
    const bool expect_bad = f.path().filename().string().rfind("bad_", 0) == 0;
    std::ifstream in(f.path(), std::ios::binary);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::istringstream is(text);
    std::string error;
    try {
      if (target == "sdpa") (void)coevo::sdp::parse_sdpa(is, f.path().string());
      else if (target == "edge_list") (void)dyn::parse_edge_list(is, f.path().string());
      else if (target == "gnep") (void)coevo::gne::parse_gnep(text, f.path().string());
      else if (target == "problem") (void)coevo::problem::parse_problem(text, f.path().string());
      else if (target == "solution") (void)coevo::sdp::parse_solution(solution, is, f.path().string());
      else if (f.path().extension() == ".mtx") (void)dyn::parse_matrix_market(is, f.path().string());
      else (void)dyn::parse_instance(text, f.path().string());
    } catch (const coevo::invalid_input& e) {
      error = e.what();
    }
    if (expect_bad) {
      EXPECT_FALSE(error.empty()) << f.path() << " was accepted";
      ++bad;
    } else {
      EXPECT_TRUE(error.empty()) << f.path() << ": " << error;
      ++good;
    }
  }
  EXPECT_GE(good, 10);
  EXPECT_GE(bad, 10);
}

}  // namespace
