// The value rules every tool applies to its options (examples/cli_common.hpp apply_number_rules,
// split_list): a numeric flag takes a finite decimal number (an integer where the option is one,
// no minus sign for an unsigned one), no option takes an empty string, a list takes no empty or
// repeated name. Each case is parsed by a CLI11 app built as the tools build theirs.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>
#include <vector>

#include "cli_common.hpp"

namespace {

struct Parsed {
  bool ok = false;
  std::string error;
};

// Parses {"tool", flag, value} with one option of each kind the tools have.
Parsed parse(const std::string& flag, const std::string& value) {
  CLI::App app{"test"};
  double tol = 1e-8;
  int max_iter = 100;
  unsigned long seed = 0;
  std::string out;
  app.add_option("--tol", tol);
  app.add_option("--max-iter", max_iter);
  app.add_option("--seed", seed);
  app.add_option("--out", out);
  coevo::cli::apply_number_rules(app);
  std::vector<std::string> args{"tool", flag, value};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  try {
    app.parse(static_cast<int>(argv.size()), argv.data());
  } catch (const CLI::ParseError& e) {
    return {false, e.what()};
  }
  return {true, ""};
}

TEST(CliOptionRules, NumericFlagsTakeFiniteDecimalNumbers) {
  for (const char* v : {"1e-8", "0.5", "-2", "+3", "1E+3", ".5", "5.", "0"}) EXPECT_TRUE(parse("--tol", v).ok) << v;
  for (const char* v : {"inf", "-inf", "nan", "NaN", "1e400", "-1e400", "0x10", "0x1p3", " 1", "1 ", "1e", "e5", "1.2.3",
                        "--", "ten", "1,5"}) {
    const auto r = parse("--tol", v);
    EXPECT_FALSE(r.ok) << "'" << v << "' accepted";
    EXPECT_NE(r.error.find("--tol"), std::string::npos) << r.error;
  }
  EXPECT_NE(parse("--tol", "1e400").error.find("finite"), std::string::npos);
}

TEST(CliOptionRules, IntegerFlagsTakeDigitsOnly) {
  for (const char* v : {"7", "+7", "-7", "0"}) EXPECT_TRUE(parse("--max-iter", v).ok) << v;
  for (const char* v : {"1.5", "1e3", "0x10", "nan", "inf", "7 ", "", "99999999999999999999"}) {
    const auto r = parse("--max-iter", v);
    EXPECT_FALSE(r.ok) << "'" << v << "' accepted";
    EXPECT_NE(r.error.find("--max-iter"), std::string::npos) << r.error;
  }
  EXPECT_TRUE(parse("--seed", "18446744073709551615").ok);
  const auto neg = parse("--seed", "-1");  // CLI11 alone wraps it to 2^64 - 1
  EXPECT_FALSE(neg.ok);
  EXPECT_NE(neg.error.find("expected an integer >= 0, found '-1'"), std::string::npos) << neg.error;
}

TEST(CliOptionRules, EmptyValuesAreRefused) {
  for (const char* flag : {"--tol", "--max-iter", "--seed", "--out"}) {
    const auto r = parse(flag, "");
    EXPECT_FALSE(r.ok) << flag;
    EXPECT_NE(r.error.find(std::string(flag) + ": expected a value, found an empty string"), std::string::npos) << r.error;
  }
  EXPECT_TRUE(parse("--out", "dir").ok);
}

TEST(CliOptionRules, ListsHaveNoEmptyOrRepeatedName) {
  EXPECT_EQ(coevo::cli::split_list("exact,reduced", "--methods"), (std::vector<std::string>{"exact", "reduced"}));
  EXPECT_EQ(coevo::cli::split_list("exact", "--methods"), (std::vector<std::string>{"exact"}));
  const auto message = [](const std::string& text) {
    try {
      (void)coevo::cli::split_list(text, "--methods");
    } catch (const coevo::invalid_input& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  EXPECT_NE(message("").find("empty name in '' (item 1)"), std::string::npos) << message("");
  EXPECT_NE(message("exact,,reduced").find("(item 2)"), std::string::npos) << message("exact,,reduced");
  EXPECT_NE(message(",exact").find("(item 1)"), std::string::npos);
  EXPECT_NE(message("exact,").find("(item 2)"), std::string::npos);
  EXPECT_NE(message("exact,reduced,exact").find("'exact' is listed twice"), std::string::npos);
  EXPECT_NE(message("caf\xe9,caf\xe9").find("caf\\xe9"), std::string::npos);  // bytes quoted escaped
}

TEST(CliOptionRules, FormatNumberReadsBack) {
  for (double v : {1e300, -1.0, 0.1, 1e-320, 123456789.125}) EXPECT_EQ(std::strtod(coevo::cli::format_number(v).c_str(), nullptr), v);
  EXPECT_EQ(coevo::cli::format_number(-1.0), "-1");
}

}  // namespace
