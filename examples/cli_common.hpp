// Shared by the command-line tools (examples/*.cpp):
//   - the exit-code table of each tool: the single source of its --help footer ("Exit codes"),
//     of the exit codes it returns, and (checked by the ctest cli_exit_codes_doc_<tool>) of the
//     tables in docs/tools.md, docs/gne.md and docs/coevolution.md;
//   - reporting: one function that prints a status and message as text or as one JSON object
//     (bad command lines included), with every string escaped (cli_output.hpp);
//   - input and output paths: a directory given as FILE is bad input, an output directory that
//     cannot be written is an I/O error, found before any computation;
//   - the memory limit for size checks before allocating (--max-memory, COEVO_MAX_MEMORY, else
//     the machine's physical memory);
//   - the rule of every numeric option (apply_number_rules): a decimal number, finite, an integer
//     where the option is one; checked on the text before CLI11 converts it.
#pragma once
#include <CLI/CLI.hpp>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <span>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "cli_output.hpp"
#include "coevo/core/errors.hpp"
#include "coevo/core/status.hpp"
#include "coevo/sdp/solver.hpp"

namespace coevo::cli {

/// One exit code of a tool: the code, the `status` word of its --json output, the meaning.
struct ExitCode {
  int code;
  std::string_view status;
  std::string_view meaning;
};

inline constexpr ExitCode sdp_exit_codes[] = {
    {0, "optimal", "solved: relative gap and both infeasibilities within --tol"},
    {2, "primal_infeasible", "(P) is infeasible: a certificate Y was found and checked"},
    {3, "dual_infeasible", "(D) is infeasible: a certificate x was found and checked"},
    {4, "max_iterations", "the iteration limit --max-iter was reached"},
    {5, "time_limit", "the wall-clock limit --time-limit was reached"},
    {6, "numerical_error", "the solver stopped on numerical trouble or a stall, tolerances not met"},
    {7, "reduced_accuracy", "solved only to reduced accuracy (the tolerances times sdp::Settings::reduced_factor)"},
    {8, "not_solved", "--check-solution: the pair misses the tolerances by more than sdp::Settings::reduced_factor times"},
    {10, "bad_input", "bad command line, unreadable or malformed file, invalid settings, or a problem above --max-memory"},
    {11, "internal_error", "an unexpected exception (a bug: please report it)"},
    {12, "io_error", "the --write-solution file cannot be written"},
};

inline constexpr ExitCode gne_exit_codes[] = {
    {0, "converged", "natural residual <= --tol"},
    {1, "max_iterations", "not converged: iteration limit --max-iter, time limit or stall"},
    {1, "infeasible", "the feasible set is empty"},
    {1, "error", "the solver failed (numerical error)"},
    {2, "not_applicable", "class gnep_player_convex: no variational reformulation"},
    {3, "reduced_accuracy", "stopped with the natural residual above --tol but within --tol times gne::Settings::reduced_factor"},
    {10, "bad_input", "bad command line, unreadable or malformed file, invalid settings"},
    {11, "internal_error", "an unexpected exception (a bug: please report it)"},
};

inline constexpr ExitCode market_exit_codes[] = {
    {0, "ok", "done: the simulation converged, or none was run (--no-simulate, --tables)"},
    {1, "bad_input", "bad command line, instance, graph or value, or a request above --max-memory"},
    {2, "not_converged", "the co-evolution did not converge within --max-steps"},
    {3, "internal_error", "an unexpected exception (a bug: please report it)"},
    {4, "io_error", "--out, --save-instance or --save-problem cannot be written"},
};

inline constexpr ExitCode design_exit_codes[] = {
    {0, "ok", "done: the simulation converged within its certified rate, or none was run (--no-simulate)"},
    {1, "bad_input", "bad command line, malformed or undesignable problem file, or a request above --max-memory"},
    {2, "not_converged", "the co-evolution did not converge within --max-steps"},
    {3, "internal_error", "an unexpected exception (a bug: please report it)"},
    {4, "io_error", "--out cannot be written"},
    {5, "rate_violation", "the observed rate of the simulation exceeds the certified rho (a bug: please report it)"},
};

inline constexpr ExitCode info_exit_codes[] = {
    {0, "ok", "the version and backends were printed"},
    {10, "bad_input", "bad command line"},
};

/// coevo-sdp's status word of a solver status (a row of sdp_exit_codes). "Solved to reduced
/// accuracy" has its own word, distinct from a numerical failure and from the iteration limit.
/// One source: the library's sdp::status_code.
inline std::string_view sdp_status(coevo::Status s) noexcept { return coevo::sdp::status_code(s); }

/// coevo-gne's status word of a solver status (a row of gne_exit_codes).
constexpr std::string_view gne_status(coevo::Status s) noexcept {
  switch (s) {
    case coevo::Status::Solved: return "converged";
    case coevo::Status::AlmostSolved: return "reduced_accuracy";
    case coevo::Status::PrimalInfeasible: return "infeasible";
    case coevo::Status::MaxIterations:
    case coevo::Status::TimeLimit:
    case coevo::Status::Stalled: return "max_iterations";
    default: return "error";
  }
}

/// The --help footer of a tool: one line "  <code> <status> <meaning>" per exit code.
inline std::string exit_code_footer(std::span<const ExitCode> table) {
  std::ostringstream os;
  os << "Exit codes (status: the \"status\" of --json output):\n";
  for (const auto& e : table) {
    std::string code = std::to_string(e.code), status(e.status);
    code.resize(std::max<std::size_t>(code.size(), 4), ' ');
    status.resize(std::max<std::size_t>(status.size(), 19), ' ');
    os << "  " << code << status << " " << e.meaning << "\n";
  }
  return os.str();
}

/// The exit code of `status` in the tool's table; a status missing from the table is a bug.
inline int exit_code_of(std::span<const ExitCode> table, std::string_view status) {
  for (const auto& e : table)
    if (e.status == status) return e.code;
  throw std::logic_error("exit-code table: no entry for status '" + std::string(status) + "'");
}

/// True when the command line holds `flag` (used before parsing, so that a bad command line is
/// reported as JSON when --json was asked for).
inline bool has_flag(int argc, char** argv, std::string_view flag) {
  for (int a = 1; a < argc; ++a)
    if (argv[a] == flag) return true;
  return false;
}

/// Prints {"status": status, "message": message} (as one JSON object on stdout when `as_json`,
/// else "tool: message" on stderr) and returns the status's exit code.
inline int report(std::string_view tool, std::span<const ExitCode> table, std::string_view status,
                  const std::string& message, bool as_json) {
  if (as_json) {
    std::cout << dump(nlohmann::json{{"status", status}, {"message", message}}) << "\n";
  } else {
    std::cerr << tool << ": " << escape_bytes(message) << "\n";
  }
  return exit_code_of(table, status);
}

/// The shortest text that reads back as v, for messages ("1e+300", "-1", "0.1").
inline std::string format_number(double v) {
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

/// What is wrong with `text` as the value of a numeric option, or "" when nothing is: it must be a
/// decimal number ([+-]digits[.digits][e[+-]digits], no hexadecimal, no "nan"/"inf", no empty
/// string, no surrounding blanks) and finite as a double; an integer option takes digits only (and
/// no minus sign when `non_negative`, CLI11's UINT).
inline std::string number_problem(const std::string& text, bool integer, bool non_negative = false) {
  const auto found = [&] { return ", found '" + escape_bytes(text) + "'"; };
  std::size_t i = 0;
  const auto digits = [&] {
    const std::size_t start = i;
    while (i < text.size() && text[i] >= '0' && text[i] <= '9') ++i;
    return i - start;
  };
  if (non_negative && !text.empty() && text[0] == '-') return "expected an integer >= 0" + found();
  if (i < text.size() && (text[i] == '+' || text[i] == '-')) ++i;
  std::size_t n = digits();
  if (integer) {
    if (n == 0 || i != text.size()) return "expected an integer (decimal digits)" + found();
    return {};
  }
  if (i < text.size() && text[i] == '.') {
    ++i;
    n += digits();
  }
  if (n > 0 && i < text.size() && (text[i] == 'e' || text[i] == 'E')) {
    ++i;
    if (i < text.size() && (text[i] == '+' || text[i] == '-')) ++i;
    if (digits() == 0) return "expected a decimal number such as 0.5 or 1e-8" + found();
  }
  if (n == 0 || i != text.size()) return "expected a decimal number such as 0.5 or 1e-8" + found();
  if (!std::isfinite(std::strtod(text.c_str(), nullptr)))
    return "expected a finite number, found '" + text + "' (beyond the range of a double)";
  return {};
}

/// The value rules of every option of a tool, in one place: an option that takes a value refuses
/// an empty string (a file name, a list, a number: "" is never meant), and an option whose value
/// is a number (CLI11 type names FLOAT, INT, UINT) applies number_problem. Call after adding the
/// options.
inline void apply_number_rules(CLI::App& app) {
  for (CLI::Option* opt : app.get_options()) {
    if (opt->get_type_size() == 0) continue;  // a flag
    opt->check(CLI::Validator(
        [](std::string& s) { return s.empty() ? std::string("expected a value, found an empty string") : std::string(); },
        "", "nonempty"));
    const std::string type = opt->get_type_name();
    const bool integer = type == "INT" || type == "UINT", non_negative = type == "UINT";
    if (!integer && type != "FLOAT") continue;
    opt->check(CLI::Validator([=](std::string& s) { return number_problem(s, integer, non_negative); }, "", "number"));
  }
}

/// The names of a comma-separated list flag (--methods a,b): throws invalid_input naming `flag`
/// on an empty list, an empty name ("a,,b", a leading or trailing comma) or a repeated name.
inline std::vector<std::string> split_list(const std::string& text, const std::string& flag) {
  std::vector<std::string> out;
  std::size_t start = 0;
  for (;;) {
    const std::size_t end = std::min(text.find(',', start), text.size());
    const std::string name = text.substr(start, end - start);
    if (name.empty())
      throw coevo::invalid_input(flag + ": expected a comma-separated list of names, found an empty name in '" +
                                 escape_bytes(text) + "' (item " + std::to_string(out.size() + 1) + ")");
    if (std::find(out.begin(), out.end(), name) != out.end())
      throw coevo::invalid_input(flag + ": '" + escape_bytes(name) + "' is listed twice in '" + escape_bytes(text) + "'");
    out.push_back(name);
    if (end == text.size()) return out;
    start = end + 1;
  }
}

/// An output file or directory that cannot be written (exit status "io_error").
class io_error : public std::runtime_error {
 public:
  explicit io_error(const std::string& what) : std::runtime_error(what) {}
};

/// Refuses a directory given where a file is read (bad input, before the reader runs).
inline void check_input_file(const std::string& path, const std::string& what) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw coevo::invalid_input(what + ": expected a file, found a directory '" + path + "'");
}

/// Creates `dir` (and its parents) and checks that a file can be written there; throws io_error
/// naming `flag`, the path and the reason otherwise.
inline void prepare_output_directory(const std::string& dir, const std::string& flag) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    throw io_error(flag + ": expected a directory, found a file '" + dir + "'");
  fs::create_directories(dir, ec);
  if (ec) throw io_error(flag + ": cannot create the directory '" + dir + "': " + ec.message());
  const fs::path probe = fs::path(dir) / ".coevo-write-test";
  {
    std::ofstream f(probe);
    if (!f) throw io_error(flag + ": cannot write into the directory '" + dir + "': " + std::strerror(errno));
  }
  fs::remove(probe, ec);
}

/// An output file opened for writing; io_error naming the path otherwise.
inline std::ofstream open_output(const std::filesystem::path& p) {
  std::ofstream f(p);
  if (!f) throw io_error("cannot write '" + p.string() + "': " + std::strerror(errno));
  return f;
}

/// Writes the gnuplot script `plots` to dir/plots.gp and, when `render` and gnuplot is installed,
/// renders it there (the PNGs of --out); notes on stderr unless quiet.
inline void write_plot_script(const std::filesystem::path& dir, std::string_view tool, const std::string& plots,
                              bool render, bool quiet) {
  open_output(dir / "plots.gp") << "# gnuplot script written by " << tool << "; re-render with: cd " << dir.string()
                                << " && gnuplot plots.gp\n"
                                << plots;
  if (!render || plots.empty()) return;
  if (std::system("command -v gnuplot > /dev/null 2>&1") == 0) {
    const std::string cmd = "cd '" + dir.string() + "' && gnuplot plots.gp > gnuplot.log 2>&1";
    if (std::system(cmd.c_str()) != 0 && !quiet)
      std::cerr << "[" << tool << "] gnuplot failed; see " << (dir / "gnuplot.log").string() << "\n";
  } else if (!quiet) {
    std::cerr << "[" << tool << "] gnuplot not found: wrote the CSV data and plots.gp only\n";
  }
}

/// Physical memory of the machine in bytes (sysconf), or 0 when unknown.
inline double physical_memory_bytes() {
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
  return pages > 0 && page > 0 ? static_cast<double>(pages) * static_cast<double>(page) : 0.0;
}

/// A byte count "<number>[K|M|G|T]" (binary multiples), e.g. "8G", "512M", "1e9". Throws
/// invalid_input naming `what` otherwise.
inline double parse_bytes(const std::string& text, const std::string& what) {
  const auto bad = [&]() {
    return coevo::invalid_input(what + ": expected a positive byte count such as 8G, 512M or 1e9, found '" +
                                escape_bytes(text) + "'");
  };
  if (text.empty()) throw bad();
  std::string number = text;
  double unit = 1.0;
  switch (text.back()) {
    case 'K': case 'k': unit = 1024.0; break;
    case 'M': case 'm': unit = 1024.0 * 1024.0; break;
    case 'G': case 'g': unit = 1024.0 * 1024.0 * 1024.0; break;
    case 'T': case 't': unit = 1024.0 * 1024.0 * 1024.0 * 1024.0; break;
    default: break;
  }
  if (unit > 1.0) number.pop_back();
  char* end = nullptr;
  errno = 0;
  const double v = number.empty() ? 0.0 : std::strtod(number.c_str(), &end);
  if (number.empty() || end != number.c_str() + number.size() || errno != 0 || !(v > 0) || !std::isfinite(v))
    throw bad();
  return v * unit;
}

/// The memory limit: `flag_value` (--max-memory) when given, else the environment variable
/// COEVO_MAX_MEMORY, else the physical memory (0 = unknown: no limit).
inline double memory_limit(const std::string& flag_value) {
  if (!flag_value.empty()) return parse_bytes(flag_value, "--max-memory");
  if (const char* env = std::getenv("COEVO_MAX_MEMORY"); env && *env) return parse_bytes(env, "COEVO_MAX_MEMORY");
  return physical_memory_bytes();
}

/// Throws invalid_input when `bytes` (an estimate of what `request` allocates) exceeds `limit`.
inline void check_memory(double bytes, double limit, const std::string& request) {
  if (limit <= 0 || bytes <= limit) return;
  std::ostringstream os;
  os.precision(3);
  os << request << ": needs about " << bytes / (1024.0 * 1024.0 * 1024.0) << " GiB, above the memory limit of "
     << limit / (1024.0 * 1024.0 * 1024.0) << " GiB (set by --max-memory, COEVO_MAX_MEMORY or the machine's memory)";
  throw coevo::invalid_input(os.str());
}

}  // namespace coevo::cli
