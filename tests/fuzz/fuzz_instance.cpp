// libFuzzer target: the instance-file readers on arbitrary bytes, from memory:
//   coevo::dynamics::parse_instance (the JSON instance file, without a base directory, so that a
//   file-valued field is a clear error and the fuzzer never opens files), and
//   coevo::dynamics::parse_matrix_market (the .mtx files an instance names).
// Expected outcomes: a value, or coevo::parse_error / coevo::invalid_input. Anything else (another
// exception, a crash, an ASan/UBSan report, a hang) is a finding. The outcome goes through
// coevo-market's --json and text output in the loop (tool_output.hpp): the message of a refused
// input (it quotes the input's bytes), the tau rule of an accepted one.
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

namespace {

[[noreturn]] void finding(const char* what) {
  std::fprintf(stderr, "fuzz_instance: %s\n", what);
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace dyn = coevo::dynamics;
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const dyn::MarketInstance inst = dyn::parse_instance(text, "fuzz.json");
    // What read_instance promises about an accepted instance.
    if (inst.N < 1 || inst.m < 1 || inst.n_F < 1) finding("accepted an instance with a zero size");
    if (inst.A_F.rows() != inst.n_F || inst.A_F.cols() != inst.n_F) finding("A_F has the wrong size");
    if (inst.B_F.rows() != inst.n_F || inst.B_F.cols() != inst.m) finding("B_F has the wrong size");
    if (inst.xbar.rows() != inst.N || inst.xbar.cols() != inst.n_F) finding("xbar has the wrong size");
    if (!(inst.tau > 0) || !std::isfinite(inst.tau)) finding("accepted a tau that is not finite and > 0");
    coevo::fuzz::check_tool_output({{"instance", "fuzz.json"}, {"tau_rule", inst.tau_rule}});
  } catch (const coevo::invalid_input& e) {  // parse_error derives from invalid_input
    coevo::fuzz::check_tool_output({{"status", "bad_input"}, {"message", e.what()}});
  }
  try {
    std::istringstream in(text);
    const coevo::SpMat M = dyn::parse_matrix_market(in, "fuzz.mtx");
    if (M.rows() < 0 || M.cols() < 0 || M.rows() > dyn::max_dimension || M.cols() > dyn::max_dimension)
      finding("accepted a Matrix Market size outside [0, max_dimension]");
    for (int k = 0; k < M.outerSize(); ++k)
      for (coevo::SpMat::InnerIterator it(M, k); it; ++it)
        if (!std::isfinite(it.value())) finding("accepted a Matrix Market entry that is not finite");
  } catch (const coevo::invalid_input& e) {
    coevo::fuzz::check_tool_output({{"status", "bad_input"}, {"message", e.what()}});
  }
  return 0;
}
