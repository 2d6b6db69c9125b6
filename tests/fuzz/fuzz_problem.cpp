// libFuzzer target: the coevo-problem/1 reader on arbitrary bytes, from memory
// (coevo::problem::parse_problem without a base directory, so a Matrix Market file name is a
// clear error and the fuzzer never opens files), with small reader limits (the validation of an
// accepted problem computes the spectral radius of A and the eigenvalues of dense weights).
// Expected outcomes: a problem, or coevo::parse_error / coevo::invalid_input. For an accepted
// problem: the sizes it promises, an exact round trip through the writer (format, parse, format
// gives the same text), and its game at omega = 0.5 is built (or refused with invalid_input).
// Anything else (another exception, a crash, an ASan/UBSan report, a hang) is a finding. The
// outcome goes through the tools' --json and text output (tool_output.hpp).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "coevo/core/errors.hpp"
#include "coevo/problem/io.hpp"
#include "tool_output.hpp"

namespace {

[[noreturn]] void finding(const char* what) {
  std::fprintf(stderr, "fuzz_problem: %s\n", what);
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace pr = coevo::problem;
  const std::string text(reinterpret_cast<const char*>(data), size);
  pr::ReadOptions limits;
  limits.max_dimension = 512;
  limits.max_dense_entries = coevo::Index{1} << 16;
  try {
    const pr::Problem pb = pr::parse_problem(text, "fuzz.json", {}, limits);
    if (pb.n() < 1 || pb.m() < 1 || pb.N() < 1) finding("accepted a problem with a zero size");
    if (pb.A.rows() != pb.n() || pb.A.cols() != pb.n()) finding("A has the wrong size");
    if (pb.B.rows() != pb.n()) finding("B has the wrong size");
    coevo::Index p = 0;
    for (const auto& a : pb.agents) {
      if (a.Kbar.rows() != pb.m() || a.Kbar.cols() < 1) finding("Kbar_i has the wrong size");
      if (a.xbar.size() != pb.n()) finding("xbar_i has the wrong size");
      p += a.p();
    }
    if (p != pb.p()) finding("p is not the sum of the p_i");
    const std::string once = pr::format_problem(pb);
    if (pr::format_problem(pr::parse_problem(once, "fuzz-roundtrip.json", {}, limits)) != once)
      finding("the writer's output does not read back to the same problem");
    try {
      const auto game = pr::make_game(pb, 0.5);
      if (game.dimension() != p) finding("the game's dimension is not p");
    } catch (const coevo::invalid_input&) {
      // e.g. the game's own convexity check on K_i' B' Q_i B K_i + R_i at its tolerance
    }
    coevo::fuzz::check_tool_output({{"problem", "fuzz.json"}, {"name", pb.name}});
  } catch (const coevo::invalid_input& e) {  // parse_error derives from invalid_input
    coevo::fuzz::check_tool_output({{"status", "bad_input"}, {"message", e.what()}});
  }
  return 0;
}
