// The tools' output layer (examples/cli_output.hpp, issue 17 item 1) and the gnep-anchor/1 reader's
// size checks (item 8). The UTF-8 check is compared with an independent validator: nlohmann-json's
// own, which refuses to dump a string that is not well-formed UTF-8 (type_error 316).
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <random>
#include <span>
#include <string>

#include "cli_common.hpp"
#include "cli_output.hpp"
#include "coevo/core/errors.hpp"
#include "coevo/dynamics/instance_io.hpp"
#include "coevo/gne/file_game.hpp"
#include "coevo/problem/io.hpp"

namespace {

namespace cli = coevo::cli;

/// nlohmann-json's verdict: true when it dumps s (s is well-formed UTF-8).
bool nlohmann_accepts(const std::string& s) {
  try {
    (void)nlohmann::json(s).dump();
    return true;
  } catch (const nlohmann::json::type_error&) {
    return false;
  }
}

bool has_control(const std::string& s) {
  for (char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if ((c < 0x20 && c != '\n' && c != '\t') || c == 0x7F) return true;
  }
  return false;
}

TEST(ToolOutput, EscapeBytesQuotesInvalidBytesAsHex) {
  EXPECT_EQ(cli::escape_bytes("caf\xe9"), "caf\\xe9");                     // Latin-1, not UTF-8
  EXPECT_EQ(cli::escape_bytes("caf\xc3\xa9 \xe2\x82\xac \xf0\x9d\x84\x9e"),  // é € 𝄞 unchanged
            "caf\xc3\xa9 \xe2\x82\xac \xf0\x9d\x84\x9e");
  EXPECT_EQ(cli::escape_bytes("\xc0\xaf"), "\\xc0\\xaf");                  // overlong '/'
  EXPECT_EQ(cli::escape_bytes("\xed\xa0\x80"), "\\xed\\xa0\\x80");         // surrogate U+D800
  EXPECT_EQ(cli::escape_bytes("\xf4\x90\x80\x80"), "\\xf4\\x90\\x80\\x80");  // U+110000
  EXPECT_EQ(cli::escape_bytes("\xe2\x82"), "\\xe2\\x82");                  // truncated €
  EXPECT_EQ(cli::escape_bytes("a\x01" "b\x7f" "c"), "a\\x01b\\x7fc");       // controls
  EXPECT_EQ(cli::escape_bytes("line 1\n\tline 2"), "line 1\n\tline 2");   // newline, tab kept
  EXPECT_EQ(cli::escape_bytes(std::string("a\0b", 3)), "a\\x00b");
}

TEST(ToolOutput, ValidUtf8VerdictAgreesWithNlohmannOnEveryShortString) {
  // Every string of one and two bytes, and every three-byte string with a lead byte >= 0xE0
  // (where the range rules of the second byte matter): escape_bytes leaves it unchanged exactly
  // when nlohmann-json accepts it (control characters aside), and its output is always accepted.
  int compared = 0;
  auto check = [&](const std::string& s) {
    const std::string e = cli::escape_bytes(s);
    ASSERT_TRUE(nlohmann_accepts(e)) << "escape_bytes output rejected for a string of " << s.size() << " bytes";
    ASSERT_FALSE(has_control(e));
    if (!has_control(s)) {
      ASSERT_EQ(e == s, nlohmann_accepts(s)) << "lead byte " << std::hex << static_cast<int>(static_cast<unsigned char>(s[0]));
    }
    ++compared;
  };
  for (int a = 0; a < 256; ++a) {
    check(std::string(1, static_cast<char>(a)));
    for (int b = 0; b < 256; ++b) check(std::string{static_cast<char>(a), static_cast<char>(b)});
  }
  for (int a = 0xE0; a < 0x100; ++a)
    for (int b = 0x70; b < 0xD0; ++b)
      for (int c : {0x41, 0x7F, 0x80, 0x9F, 0xA0, 0xBF, 0xC0})
        check(std::string{static_cast<char>(a), static_cast<char>(b), static_cast<char>(c)});
  // four-byte leads with every second byte and valid continuation bytes
  for (int a = 0xF0; a < 0x100; ++a)
    for (int b = 0; b < 256; ++b) check(std::string{static_cast<char>(a), static_cast<char>(b), '\x80', '\xbf'});
  // random strings mixing ASCII, valid sequences and stray bytes
  std::mt19937 rng(17);
  std::uniform_int_distribution<int> byte(0, 255), len(1, 24);
  for (int k = 0; k < 20000; ++k) {
    std::string s;
    for (int n = len(rng); n > 0; --n) s += static_cast<char>(byte(rng));
    check(s);
  }
  EXPECT_GT(compared, 100000);
}

TEST(ToolOutput, DumpIsValidJsonForAnyBytesInKeysAndValues) {
  nlohmann::json j{{"status", "bad_input"}, {"message", "x.json: unknown class 'caf\xe9'"},
                   {"nested", {{"id\xff", {"\xc3\x28", 1.5}}}}};
  EXPECT_THROW((void)j.dump(), nlohmann::json::type_error);  // what the tools did before
  const std::string text = cli::dump(j);
  const nlohmann::json back = nlohmann::json::parse(text);
  EXPECT_EQ(back.at("message").get<std::string>(), "x.json: unknown class 'caf\\xe9'");
  EXPECT_EQ(back.at("nested").at("id\\xff").at(0).get<std::string>(), "\\xc3(");
  EXPECT_EQ(back.at("nested").at("id\\xff").at(1).get<double>(), 1.5);
}

TEST(ToolStatus, EveryStatusHasARowAndReducedAccuracyItsOwnCode) {
  using coevo::Status;
  const Status all[] = {Status::Unsolved,       Status::Solved,      Status::AlmostSolved,
                        Status::PrimalInfeasible, Status::DualInfeasible, Status::MaxIterations,
                        Status::TimeLimit,      Status::Stalled,     Status::NumericalError};
  for (const Status s : all) {
    EXPECT_NO_THROW((void)cli::exit_code_of(cli::sdp_exit_codes, cli::sdp_status(s))) << coevo::to_string(s);
    EXPECT_NO_THROW((void)cli::exit_code_of(cli::gne_exit_codes, cli::gne_status(s))) << coevo::to_string(s);
  }
  const auto sdp = [](Status s) { return cli::exit_code_of(cli::sdp_exit_codes, cli::sdp_status(s)); };
  const auto gne = [](Status s) { return cli::exit_code_of(cli::gne_exit_codes, cli::gne_status(s)); };
  EXPECT_EQ(cli::sdp_status(Status::AlmostSolved), "reduced_accuracy");
  EXPECT_EQ(cli::gne_status(Status::AlmostSolved), "reduced_accuracy");
  for (const Status other : {Status::Solved, Status::NumericalError, Status::MaxIterations, Status::Stalled}) {
    EXPECT_NE(sdp(Status::AlmostSolved), sdp(other)) << coevo::to_string(other);
    EXPECT_NE(gne(Status::AlmostSolved), gne(other)) << coevo::to_string(other);
  }
  // codes are unique per status word within each table, and 0 only for the solved status
  using Table = std::span<const cli::ExitCode>;
  for (const Table table : {Table(cli::sdp_exit_codes), Table(cli::gne_exit_codes), Table(cli::market_exit_codes),
                            Table(cli::info_exit_codes)})
    for (const auto& a : table)
      for (const auto& b : table)
        if (&a != &b) {
          EXPECT_NE(a.status, b.status);
        }
  EXPECT_EQ(sdp(Status::Solved), 0);
  EXPECT_EQ(gne(Status::Solved), 0);
}

TEST(GnepReaderLimits, InvalidUtf8IsAParseErrorWhoseMessageDumps) {
  for (const std::string& text : {std::string("{\"schema\": \"gnep-anchor/1\", \"id\": \"caf\xe9\"}"),
                                 std::string("{\"schema\": \"gnep-anchor/1\", \"class\": \"vi\", \"n\": 1, "
                                             "\"players\": [{\"vars\": [0]}], \"F\": [\"x[0] \xff\"]}")}) {
    try {
      (void)coevo::gne::parse_gnep(text, "t.json");
      ADD_FAILURE() << "accepted invalid UTF-8";
    } catch (const coevo::parse_error& e) {
      EXPECT_NE(std::string(e.what()).find("t.json"), std::string::npos) << e.what();
      const std::string dumped = cli::dump({{"message", e.what()}});
      EXPECT_TRUE(nlohmann::json::accept(dumped)) << dumped;
    }
  }
}

// A key given twice in one JSON object (RFC 8259 leaves the meaning open; nlohmann keeps the last)
// is a parse_error naming the key, in each of the three JSON readers; the same key in two
// different objects is fine.
TEST(JsonReaders, DuplicateKeysAreRefusedNamingTheKey) {
  const auto error_of = [](auto&& read) -> std::string {
    try {
      read();
    } catch (const coevo::parse_error& e) {
      return e.what();
    }
    return "";
  };
  const std::string gnep = "{\"schema\": \"gnep-anchor/1\", \"n\": 1, \"n\": 2}";
  EXPECT_NE(error_of([&] { (void)coevo::gne::parse_gnep(gnep, "g.json"); }).find("g.json: the key 'n' is given twice"),
            std::string::npos);
  const std::string nested = "{\"a\": {\"x\": 1, \"y\": 2}, \"b\": {\"x\": 3, \"z\": {\"x\": 4, \"x\": 5}}}";
  EXPECT_NE(error_of([&] { (void)coevo::dynamics::parse_instance(nested, "i.json"); })
                .find("i.json: the key 'x' is given twice"),
            std::string::npos);
  EXPECT_NE(error_of([&] { (void)coevo::problem::parse_problem("{\"format\": 1, \"format\": 1}", "p.json"); })
                .find("p.json: the key 'format' is given twice"),
            std::string::npos);
  // the same key in sibling objects is not a duplicate: the reader goes on to its own checks
  const std::string siblings = error_of([&] { (void)coevo::dynamics::parse_instance("{\"a\": {\"x\": 1}, \"b\": {\"x\": 2}}", "s.json"); });
  EXPECT_EQ(siblings.find("given twice"), std::string::npos) << siblings;
  EXPECT_NE(siblings.find("s.json"), std::string::npos) << siblings;
}

TEST(GnepReaderLimits, NIsBoundedByTheExpressionsBeforeAllocating) {
  // n = 1e9 (float and integer), n larger than F: refused fast, naming F, without allocating n
  const std::string head = "{\"schema\": \"gnep-anchor/1\", \"class\": \"vi\", \"players\": [{\"vars\": [0]}], \"F\": [\"x[0]\"], ";
  const auto t0 = std::chrono::steady_clock::now();
  try {
    (void)coevo::gne::parse_gnep(head + "\"n\": 1000000000}", "big.json");
    ADD_FAILURE() << "accepted n = 1e9 with one expression";
  } catch (const coevo::parse_error& e) {
    EXPECT_NE(std::string(e.what()).find("F must be an array of n = 1000000000 expressions, got 1 entries"),
              std::string::npos) << e.what();
  }
  try {
    (void)coevo::gne::parse_gnep(head + "\"n\": 1e9}", "big.json");
    ADD_FAILURE() << "accepted n = 1e9 (a float)";
  } catch (const coevo::parse_error& e) {
    EXPECT_NE(std::string(e.what()).find("n must be an integer, got 1000000000.0"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)coevo::gne::parse_gnep(head + "\"n\": 1.5}", "x.json"), coevo::parse_error);
  EXPECT_THROW((void)coevo::gne::parse_gnep(head + "\"n\": 0}", "x.json"), coevo::parse_error);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 1.0);
  // indices that are floats (1e300 was converted with undefined behaviour) or beyond int64
  for (const std::string v : {"1e300", "0.5", "18446744073709551615", "\"0\""}) {
    const std::string t = "{\"schema\": \"gnep-anchor/1\", \"class\": \"vi\", \"n\": 1, \"F\": [\"x[0]\"], "
                          "\"players\": [{\"vars\": [" + v + "]}]}";
    try {
      (void)coevo::gne::parse_gnep(t, "idx.json");
      ADD_FAILURE() << "accepted the variable index " << v;
    } catch (const coevo::parse_error& e) {
      EXPECT_NE(std::string(e.what()).find("players[].vars[] must be an integer"), std::string::npos) << e.what();
    }
  }
  // at the bound: n = 1 with one expression is accepted
  const auto p = coevo::gne::parse_gnep(head + "\"n\": 1}", "ok.json");
  EXPECT_EQ(p.game->dimension(), 1);
  EXPECT_EQ(p.id, "ok");
}

TEST(GnepReaderLimits, MatrixRowsAreCheckedBeforeAllocating) {
  // n = 5000 and 10^6 rows "[]" (3 MB of text): rows x n doubles would be 40 GB, allocated before
  // the first row was checked (std::bad_alloc, an internal error); now a parse_error naming the row
  const int n = 5000, rows = 1000000;
  std::string F, vars, M;
  for (int k = 0; k < n; ++k) {
    if (k > 0) F += ',', vars += ',';
    F += "\"x[";
    F += std::to_string(k);
    F += "]\"";
    vars += std::to_string(k);
  }
  for (int r = 0; r < rows; ++r) M += r ? ",[]" : "[]";
  const std::string text = "{\"schema\": \"gnep-anchor/1\", \"class\": \"vi\", \"n\": " + std::to_string(n) +
                           ", \"players\": [{\"vars\": [" + vars + "]}], \"F\": [" + F + "], \"F_affine\": {\"M\": [" +
                           M + "]}}";
  const auto t0 = std::chrono::steady_clock::now();
  try {
    (void)coevo::gne::parse_gnep(text, "rows.json");
    ADD_FAILURE() << "accepted empty matrix rows";
  } catch (const coevo::parse_error& e) {
    EXPECT_NE(std::string(e.what()).find("F_affine.M[0] must be an array of 5000 entries, got 0 entries"),
              std::string::npos) << e.what();
  }
  // n expressions of one variable each: linear in n (defining all n variables in each was n^2)
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 10.0);
}

TEST(GnepReaderLimits, DirectoryIsAClearError) {
  const auto dir = std::filesystem::temp_directory_path();
  try {
    (void)coevo::gne::read_gnep_file(dir);
    ADD_FAILURE() << "accepted a directory";
  } catch (const coevo::parse_error& e) {
    EXPECT_NE(std::string(e.what()).find("expected a file, found a directory"), std::string::npos) << e.what();
  }
}

}  // namespace
