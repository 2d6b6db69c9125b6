// libFuzzer target: the solution reader of coevo-sdp --check-solution, coevo::sdp::parse_solution
// (CSDP's layout), on arbitrary bytes for a fixed problem with a dense and a diagonal block.
// Expected outcomes: a SolutionFile, or coevo::parse_error / coevo::invalid_input (the "clear
// error"). Anything else (another exception, a crash, an ASan/UBSan report, a hang) is a finding.
// An accepted solution must survive write_solution -> parse_solution unchanged, and its check
// (check_solution, tolerance_merit: what --check-solution prints) must not fail. The message of a
// refused file goes through coevo-sdp's --json and text output in the loop (tool_output.hpp).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>

#include "coevo/core/errors.hpp"
#include "coevo/sdp/certificate.hpp"
#include "coevo/sdp/sdpa_io.hpp"
#include "solution_problem.hpp"
#include "tool_output.hpp"

namespace {

[[noreturn]] void finding(const char* what) {
  std::fprintf(stderr, "fuzz_solution: %s\n", what);
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const coevo::sdp::Problem problem = coevo::fuzz::solution_problem();
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::istringstream in(text);
  coevo::sdp::SolutionFile sol;
  try {
    sol = coevo::sdp::parse_solution(problem, in, "fuzz");
  } catch (const coevo::invalid_input& e) {  // parse_error derives from invalid_input
    coevo::fuzz::check_tool_output({{"status", "bad_input"}, {"message", e.what()}});
    return 0;
  }
  std::ostringstream out;
  coevo::sdp::write_solution(problem, sol.x, sol.X, sol.Y, out);
  std::istringstream back(out.str());
  const coevo::sdp::SolutionFile again = coevo::sdp::parse_solution(problem, back, "round trip");
  if (again.x != sol.x) finding("write_solution -> parse_solution changed x");
  for (std::size_t k = 0; k < problem.blocks.size(); ++k)
    if (again.X.blocks[k] != sol.X.blocks[k] || again.Y.blocks[k] != sol.Y.blocks[k])
      finding("write_solution -> parse_solution changed X or Y");
  const auto chk = coevo::sdp::check_solution(problem, sol.x, sol.Y, sol.has_X ? &sol.X : nullptr);
  const double merit = coevo::sdp::tolerance_merit(chk, 1e-8, 1e-8);
  if (!(merit >= 0.0)) finding("tolerance_merit is negative or NaN");
  coevo::fuzz::check_tool_output({{"status", merit <= 1.0 ? "optimal" : "not_solved"}, {"merit", merit}});
  return 0;
}
