// libFuzzer target: the SDPA sparse reader, coevo::sdp::parse_sdpa, on arbitrary bytes.
// Expected outcomes: a Problem, or coevo::parse_error / coevo::invalid_input (the "clear error").
// Anything else (another exception, a crash, an ASan/UBSan report, a hang) is a finding.
// A problem that was accepted must also survive write_sdpa -> parse_sdpa unchanged, so a value
// that the reader silently mangles is caught as well. The message of a refused file goes through
// coevo-sdp's --json and text output in the loop (tool_output.hpp): it quotes the file's bytes.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>

#include "coevo/core/errors.hpp"
#include "coevo/sdp/sdpa_io.hpp"
#include "tool_output.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::istringstream in(text);
  coevo::sdp::Problem p;
  try {
    p = coevo::sdp::parse_sdpa(in, "fuzz");
  } catch (const coevo::invalid_input& e) {  // parse_error derives from invalid_input
    coevo::fuzz::check_tool_output({{"status", "bad_input"}, {"message", e.what()}});
    return 0;
  }
  std::ostringstream out;
  coevo::sdp::write_sdpa(p, out);  // validates: must not throw on an accepted problem
  std::istringstream back(out.str());
  const coevo::sdp::Problem q = coevo::sdp::parse_sdpa(back, "round trip");
  if (!(q.blocks == p.blocks && q.c == p.c && q.F == p.F)) {
    std::fputs("fuzz_sdpa: write_sdpa -> parse_sdpa changed an accepted problem\n", stderr);
    std::abort();
  }
  return 0;
}
