// The fuzz targets' copy of what a command-line tool does with a reader's outcome: the message of
// a refused input, or fields of an accepted one, serialised as the tool's --json output and its
// text output (examples/cli_output.hpp). Both must hold for any bytes: the JSON parses back and
// is valid UTF-8 (nlohmann's strict dump would throw type_error 316 otherwise), and the text has
// no invalid UTF-8 and no control characters other than newline and tab.
#pragma once
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_output.hpp"

namespace coevo::fuzz {

[[noreturn]] inline void output_finding(const char* what, const std::string& text) {
  std::fprintf(stderr, "tool output: %s (%zu bytes)\n", what, text.size());
  std::abort();
}

/// Serialises `j` as a tool would (cli::dump, cli::escape_bytes on each string for the text
/// output) and checks the result.
inline void check_tool_output(const nlohmann::json& j) {
  std::string text;
  try {
    text = cli::dump(j);
  } catch (const nlohmann::json::exception&) {
    output_finding("cli::dump threw (a string escape_bytes did not make valid UTF-8)", text);
  }
  try {
    if (nlohmann::json::parse(text) != cli::escaped(j)) output_finding("the --json output does not parse back to its value", text);
  } catch (const nlohmann::json::exception&) {
    output_finding("the --json output is not valid JSON", text);
  }
  for (const auto& [key, value] : j.items()) {
    if (!value.is_string()) continue;
    const std::string line = cli::escape_bytes(value.get_ref<const std::string&>());
    for (std::size_t i = 0; i < line.size();) {
      const auto c = static_cast<unsigned char>(line[i]);
      if (c < 0x80) {
        if ((c < 0x20 && c != '\n' && c != '\t') || c == 0x7F) output_finding("a control character in the text output", line);
        ++i;
      } else {
        const std::size_t len = cli::utf8_sequence_length(line, i);
        if (len == 0) output_finding("invalid UTF-8 in the text output", line);
        i += len;
      }
    }
  }
}

}  // namespace coevo::fuzz
