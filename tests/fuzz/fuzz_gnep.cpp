// libFuzzer target: the gnep-anchor/1 reader, coevo::gne::parse_gnep (from memory, opens no file),
// on arbitrary bytes, with coevo-gne's --json and text output of the outcome in the loop
// (tool_output.hpp): the message of a refused file, or the id, class and player names of an
// accepted one (strings the file chose, so any bytes).
// Expected outcomes: a FileProblem, or coevo::parse_error / coevo::invalid_input. Anything else
// (another exception, a crash, an ASan/UBSan report, a hang, a failed output check) is a finding.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "coevo/core/errors.hpp"
#include "coevo/gne/file_game.hpp"
#include "tool_output.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const coevo::gne::FileProblem prob = coevo::gne::parse_gnep(text, "fuzz.json");
    // What read_gnep_file promises about an accepted file.
    const auto& g = *prob.game;
    if (g.dimension() < 1 || g.num_agents() < 1) {
      std::fputs("fuzz_gnep: accepted a game without variables or players\n", stderr);
      std::abort();
    }
    if (g.local_set().dimension() != g.dimension()) {
      std::fputs("fuzz_gnep: the local set's dimension differs from n\n", stderr);
      std::abort();
    }
    nlohmann::json out{{"file", "fuzz.json"}, {"id", prob.id}, {"title", prob.title},
                       {"class", coevo::gne::to_string(prob.problem_class)}, {"players", prob.player_names}};
    coevo::fuzz::check_tool_output(out);
  } catch (const coevo::invalid_input& e) {  // parse_error derives from invalid_input
    coevo::fuzz::check_tool_output({{"status", "bad_input"}, {"message", e.what()}});
  }
  return 0;
}
