// The coevo-problem/1 file format (docs/problem-format.md): one JSON object with
// "schema": "coevo-problem/1", the LTI pair, the agents (Kbar_i, Q_i, xbar_i, R_i, r_i, Y_i and an
// optional polyhedron), shared and state-dependent rows, optional next-state bounds and x0.
// Matrices are inline (a list of rows, or {"rows", "cols", "entries": [[i, j, v], ...]}) or the
// name of a Matrix Market file beside the JSON file. Every failure is a coevo::parse_error naming
// the file and the field ("market.json: agents[1]: field 'Kbar': has 4 rows, expected 5");
// unknown fields are refused; every size is checked against the limits before anything is
// allocated.
//
//   auto pb = coevo::problem::read_problem("examples/thermal.json");
//   coevo::problem::write_problem(pb, "out/thermal.json");   // read_problem gives pb back exactly
#pragma once
#include <string>

#include "coevo/core/types.hpp"
#include "coevo/problem/problem.hpp"

namespace coevo::problem {

inline constexpr const char* kSchema = "coevo-problem/1";

/// Reader limits (docs/problem-format.md, "Limits"): n, m, every p_i, their sum p and every row
/// count at most max_dimension = 2^24; a dense matrix (Q_i dense, Kbar_i, R_i, polyhedron G) at
/// most max_dense_entries numbers (2^28 = 2 GiB by default; lower it to bound memory, as the
/// tools' --max-memory does).
struct ReadOptions {
  Index max_dimension = Index{1} << 24;
  Index max_dense_entries = Index{1} << 28;
};

/// Reads a coevo-problem/1 file; Matrix Market files are resolved beside it. The problem is
/// checked (Problem::check; its invalid_input becomes a parse_error naming the file).
[[nodiscard]] Problem read_problem(const std::string& path, const ReadOptions& options = {});
/// The same over JSON text; `source` names it in messages. File-valued matrices are resolved
/// relative to `base_dir`; with `base_dir` empty they are refused (untrusted text never makes the
/// reader open a file).
[[nodiscard]] Problem parse_problem(const std::string& json_text, const std::string& source = "<memory>",
                                    const std::string& base_dir = {}, const ReadOptions& options = {});

struct WriteOptions {
  /// Write A and B as Matrix Market files beside the JSON (<stem>.A.mtx, <stem>.B.mtx) instead
  /// of inline entries.
  bool external_matrices = false;
};

/// Writes `problem` (validated first) as coevo-problem/1; numbers round-trip exactly.
void write_problem(const Problem& problem, const std::string& path, const WriteOptions& options = {});
/// The JSON text alone (inline matrices).
[[nodiscard]] std::string format_problem(const Problem& problem);

}  // namespace coevo::problem
