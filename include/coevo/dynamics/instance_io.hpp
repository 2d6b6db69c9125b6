// Instance files (docs/instance-format.md): a whole case-study instance as one JSON file of
// scalars and per-firm data whose matrix and graph fields are either inline (row-major lists of
// rows, lists of [i, j] pairs) or names of Matrix Market (.mtx) / edge-list files beside it.
// The reference instances of the test data (reference/*.instance.json) are the all-inline case.
#pragma once
#include <iosfwd>
#include <string>
#include <utility>
#include <vector>

#include "coevo/core/types.hpp"
#include "coevo/dynamics/case_study.hpp"

namespace coevo::dynamics {

/// Reads an instance: `path` is a directory (reads DIR/instance.json) or a JSON file. Optional
/// fields are derived: budget = p upsilon varrho, tau from tau_rule/tau_factor, A and B from the
/// network (eq:LTI_network). A_F must be Schur. Throws coevo::parse_error naming the file, the
/// field and the problem.
[[nodiscard]] MarketInstance read_instance(const std::string& path);

/// The same reader over JSON text in memory; `source` names it in error messages. File-valued
/// fields are resolved relative to `base_dir`; with `base_dir` empty they are refused (a
/// parse_error naming the field), so untrusted text never makes the reader open a file.
[[nodiscard]] MarketInstance parse_instance(const std::string& json_text, const std::string& source = "<memory>",
                                            const std::string& base_dir = {});

/// Limits of every reader in this header (docs/fuzzing.md, "Reader limits"): N, m, nF, node ids
/// of an edge list (< max_dimension) and Matrix Market rows/cols are at most max_dimension = 2^24;
/// the dense N x nF targets at most max_dense_entries = 2^28 numbers (2 GiB). Larger input is a
/// parse_error naming the line or field, never an attempt to allocate it.
inline constexpr Index max_dimension = Index{1} << 24;
inline constexpr Index max_dense_entries = Index{1} << 28;

/// Writes DIR/instance.json, DIR/edges.txt, DIR/W_FI.mtx, DIR/A_F.mtx, DIR/B_F.mtx (and
/// DIR/xbar.mtx when a target is not a constant vector); creates DIR. Every number is written
/// with 17 significant digits, so read_instance(write_instance(x)) == x exactly.
void write_instance(const MarketInstance& inst, const std::string& dir);

/// Edge list: one edge "i j" or "i j w" per line, 0-based, '#' or '%' starts a comment.
struct EdgeListEntry {
  Index i = 0;
  Index j = 0;
  double w = 1.0;
};
[[nodiscard]] std::vector<EdgeListEntry> read_edge_list(const std::string& path);
/// The same over a stream; `source` names it in error messages.
[[nodiscard]] std::vector<EdgeListEntry> parse_edge_list(std::istream& in, const std::string& source = "<stream>");
void write_edge_list(const std::string& path, const std::vector<std::pair<Index, Index>>& edges);

/// Matrix Market: "coordinate real general|symmetric" and "array real general" are read;
/// write_matrix_market writes "coordinate real general" with 17 significant digits.
[[nodiscard]] SpMat read_matrix_market(const std::string& path);
/// The same over a stream; `source` names it in error messages.
[[nodiscard]] SpMat parse_matrix_market(std::istream& in, const std::string& source = "<stream>");
void write_matrix_market(const std::string& path, const SpMat& M);

}  // namespace coevo::dynamics
