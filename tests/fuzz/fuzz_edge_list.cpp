// libFuzzer target: the edge-list reader, coevo::dynamics::parse_edge_list, on arbitrary bytes.
// Expected outcomes: a list of edges, or coevo::parse_error / coevo::invalid_input. Anything else
// (another exception, a crash, an ASan/UBSan report, a hang) is a finding, and so is an accepted
// edge that breaks the documented contract (ids in [0, max_dimension), weight finite and > 0).
// The message of a refused list goes through coevo-market's --json and text output in the loop
// (tool_output.hpp): it quotes the list's bytes.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>

#include "coevo/core/errors.hpp"
#include "coevo/dynamics/instance_io.hpp"
#include "tool_output.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace dyn = coevo::dynamics;
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  try {
    for (const auto& e : dyn::parse_edge_list(in, "fuzz.txt"))
      if (e.i < 0 || e.j < 0 || e.i >= dyn::max_dimension || e.j >= dyn::max_dimension ||
          !std::isfinite(e.w) || !(e.w > 0)) {
        std::fputs("fuzz_edge_list: accepted an edge outside the documented contract\n", stderr);
        std::abort();
      }
  } catch (const coevo::invalid_input& e) {  // parse_error derives from invalid_input
    coevo::fuzz::check_tool_output({{"status", "bad_input"}, {"message", e.what()}});
  }
  return 0;
}
