// SDPA sparse format (.dat-s) reader and writer, and a CSDP-style solution writer and reader.
//
// File layout (1-based indices in the file; Problem is 0-based):
//   comment lines beginning with '"' or '*' before the data
//   m                      (rest of the line ignored, e.g. "174 =mdim")
//   nblocks                (rest of the line ignored)
//   s_1 s_2 ... s_nblocks  (s_k < 0: diagonal (LP) block of size |s_k|; all on this one line)
//   c_1 ... c_m            (all on this one line; a short line is a parse_error naming it)
//   matno blkno i j value  (one entry per line; matno 0 = F_0; upper triangle, i > j is swapped)
// Every F_i (i = 1..m) needs at least one nonzero entry: an empty constraint matrix is refused as
// CSDP refuses it (docs/sdp.md, "SDPA sparse files"); F_0 may be empty.
// The punctuation `{ } ( ) ,` is treated as white space, a leading '+' is accepted.
// Malformed input throws coevo::parse_error naming the source, the line and what was expected.
// Limits: a dense block has size <= max_dense_block_size (2^16: its n x n storage alone is
// 32 GiB; SDPLIB's largest is 7000) and a diagonal block <= max_diagonal_block_size (2^26);
// m is bounded by the data present (c_1 ... c_m is read before anything of size m is allocated).
#pragma once
#include <filesystem>
#include <iosfwd>
#include <string>

#include "coevo/sdp/problem.hpp"

namespace coevo::sdp {

/// Largest dense block (|s_k| of a block with s_k > 0) parse_sdpa accepts.
inline constexpr long max_dense_block_size = 1L << 16;
/// Largest diagonal (LP) block (|s_k| of a block with s_k < 0) parse_sdpa accepts.
inline constexpr long max_diagonal_block_size = 1L << 26;

/// Parses SDPA sparse text from `in`; `source` names it in error messages.
Problem parse_sdpa(std::istream& in, const std::string& source = "<stream>");

/// Reads an SDPA sparse file. Throws coevo::parse_error (file missing or malformed).
Problem read_sdpa(const std::filesystem::path& path);

/// Writes `problem` in SDPA sparse format with 17 significant digits (round-trips exactly).
/// Entries are written as stored (repeated positions stay repeated). Validates first.
void write_sdpa(const Problem& problem, std::ostream& out);
void write_sdpa(const Problem& problem, const std::filesystem::path& path);

/// Writes a solution in CSDP's layout: line 1 the x vector; then "1 blk i j v" for the upper
/// triangle of the primal slack X = sum x_i F_i - F_0 and "2 blk i j v" for Y (1-based).
void write_solution(const Problem& problem, const Vec& x, const BlockMatrix& X,
                    const BlockMatrix& Y, std::ostream& out);

/// A primal-dual pair as a solution file gives it (write_solution's layout, which is CSDP's:
/// `csdp FILE SOL` writes y = SDPA's x, then "1 ..." for its Z = X and "2 ..." for its X = Y).
struct SolutionFile {
  Vec x;          ///< (P) variable, m entries
  BlockMatrix X;  ///< the slack as written (matrix 1); entries not in the file are 0
  BlockMatrix Y;  ///< (D) variable (matrix 2); entries not in the file are 0
  bool has_X = false;  ///< the file gave at least one entry of X (else X is only the zero default)
};

/// Parses a solution of `problem` in CSDP's layout from `in` (`source` names it in messages):
/// optional comment lines ('"' or '*'); x on one line, exactly m decimal numbers; then entries
/// "w blk i j value" (w = 1 for X, 2 for Y; 1-based; i > j is swapped, an entry of a diagonal
/// block needs i = j; each position at most once). Values must be finite, |value| <= max_abs_value.
/// Malformed input throws coevo::parse_error naming the source, the line and what was expected.
SolutionFile parse_solution(const Problem& problem, std::istream& in, const std::string& source = "<stream>");

/// Reads a solution file of `problem` (parse_solution). Throws coevo::parse_error.
SolutionFile read_solution(const Problem& problem, const std::filesystem::path& path);

}  // namespace coevo::sdp
