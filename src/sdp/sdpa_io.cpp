// SDPA sparse format reader/writer and the CSDP-layout solution files (see
// include/coevo/sdp/sdpa_io.hpp for the layouts).
#include "coevo/sdp/sdpa_io.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <istream>
#include <ostream>
#include <sstream>
#include <string>
#include <vector>

#include "coevo/core/text_lines.hpp"

namespace coevo::sdp {
namespace {

class Tokenizer {
 public:
  Tokenizer(std::istream& in, std::string source) : m_in(in), m_source(std::move(source)) {}

  /// Skips the comment lines that may precede the data.
  void skip_leading_comments() {
    while (read_line()) {
      const auto pos = m_line.find_first_not_of(" \t\r");
      if (pos == std::string::npos) continue;
      if (m_line[pos] == '"' || m_line[pos] == '*') continue;
      m_have_line = true;
      return;
    }
  }

  /// Next token, crossing lines; empty string at end of input.
  std::string next() {
    for (;;) {
      if (m_have_line) {
        while (m_pos < m_line.size() && is_space(m_line[m_pos])) ++m_pos;
        if (m_pos < m_line.size()) {
          const auto start = m_pos;
          while (m_pos < m_line.size() && !is_space(m_line[m_pos])) ++m_pos;
          return m_line.substr(start, m_pos - start);
        }
      }
      if (!read_line()) return {};
      m_have_line = true;
    }
  }

  /// Tokens of the rest of the current line (or of the next non-blank line when the current
  /// one is exhausted); empty at end of input.
  std::vector<std::string> next_line_tokens() {
    std::vector<std::string> out;
    for (;;) {
      if (!m_have_line || m_pos >= m_line.size() || only_space_left()) {
        if (!read_line()) return out;
        m_have_line = true;
      }
      while (m_pos < m_line.size()) {
        while (m_pos < m_line.size() && is_space(m_line[m_pos])) ++m_pos;
        if (m_pos >= m_line.size()) break;
        const auto start = m_pos;
        while (m_pos < m_line.size() && !is_space(m_line[m_pos])) ++m_pos;
        out.push_back(m_line.substr(start, m_pos - start));
      }
      if (!out.empty()) return out;
    }
  }

  /// Drops what is left of the current line.
  void skip_rest_of_line() { m_pos = m_line.size(); }

  [[noreturn]] void fail(const std::string& what) const {
    throw parse_error(m_source + ":" + std::to_string(m_lineno) + ": " + what);
  }
  [[noreturn]] void fail_at(long line, const std::string& what) const {
    throw parse_error(m_source + ":" + std::to_string(line) + ": " + what);
  }
  [[nodiscard]] long lineno() const noexcept { return m_lineno; }
  /// True when no further non-blank line follows (a following line becomes the current one,
  /// unconsumed).
  [[nodiscard]] bool at_end() {
    while (!m_have_line || only_space_left()) {
      if (!read_line()) return true;
      m_have_line = true;
    }
    return false;
  }

  long parse_int(const std::string& tok, const std::string& what) const {
    if (tok.empty()) fail("unexpected end of file, expected " + what);
    const char* s = tok.c_str();
    if (*s == '+') ++s;
    char* end = nullptr;
    errno = 0;
    const long v = std::strtol(s, &end, 10);
    // (end must reach the token's end: a NUL byte inside the token is not its end)
    if (end == s || end != tok.c_str() + tok.size() || errno == ERANGE)
      fail("expected " + what + " (an integer), found '" + quoted(tok) + "'");
    return v;
  }

  /// A decimal number as SDPA and CSDP write them ([+-]digits[.digits][e[+-]digits]); strtod's
  /// hexadecimal floats, "inf" and "nan" are refused like any other token that is not one.
  double parse_double(const std::string& tok, const std::string& what) const {
    if (tok.empty()) fail("unexpected end of file, expected " + what);
    if (!is_decimal(tok)) {
      const bool special = tok.find_first_of("nNiI") != std::string::npos && tok.find_first_of("0123456789") == std::string::npos;
      if (special) fail(what + " is not finite: '" + quoted(tok) + "'");
      fail("expected " + what + " (a decimal number), found '" + quoted(tok) + "'");
    }
    const char* s = tok.c_str();
    if (*s == '+') ++s;
    const double v = std::strtod(s, nullptr);
    if (!std::isfinite(v)) fail(what + " is not finite: '" + tok + "'");
    return v;
  }

 private:
  // A token for a message: a NUL byte written \x00 (what() is a C string and would end there; the
  // tools escape every other byte, cli_output.hpp).
  static std::string quoted(const std::string& tok) {
    std::string out;
    for (char ch : tok) {
      if (ch == '\0') out += "\\x00";
      else out += ch;
    }
    return out;
  }
  static bool is_decimal(const std::string& t) {
    std::size_t i = 0, n = 0;
    const auto digits = [&] {
      const std::size_t start = i;
      while (i < t.size() && t[i] >= '0' && t[i] <= '9') ++i;
      return i - start;
    };
    if (i < t.size() && (t[i] == '+' || t[i] == '-')) ++i;
    n = digits();
    if (i < t.size() && t[i] == '.') {
      ++i;
      n += digits();
    }
    if (n == 0) return false;
    if (i < t.size() && (t[i] == 'e' || t[i] == 'E')) {
      ++i;
      if (i < t.size() && (t[i] == '+' || t[i] == '-')) ++i;
      if (digits() == 0) return false;
    }
    return i == t.size();
  }
  static bool is_space(char ch) {
    return ch == ' ' || ch == '\t' || ch == '\r' || ch == '\n' || ch == '{' || ch == '}' ||
           ch == '(' || ch == ')' || ch == ',';
  }
  bool only_space_left() const {
    for (auto p = m_pos; p < m_line.size(); ++p)
      if (!is_space(m_line[p])) return false;
    return true;
  }
  // One line (coevo::read_text_line: "\n", "\r\n" and a lone "\r" end it; a UTF-8 byte-order
  // mark at the start of the file is skipped).
  bool read_line() {
    m_pos = 0;
    if (!read_text_line(m_in, m_line, m_lineno == 0)) {
      m_have_line = false;
      return false;
    }
    ++m_lineno;
    return true;
  }

  std::istream& m_in;
  std::string m_source;
  std::string m_line;
  std::size_t m_pos = 0;
  long m_lineno = 0;
  bool m_have_line = false;
};

}  // namespace

Problem parse_sdpa(std::istream& in, const std::string& source) {
  Tokenizer tk(in, source);
  tk.skip_leading_comments();
  Problem p;

  const long m = tk.parse_int(tk.next(), "the number of constraint matrices m");
  if (m < 0) tk.fail("m must be >= 0, found " + std::to_string(m));
  tk.skip_rest_of_line();
  const long nb = tk.parse_int(tk.next(), "the number of blocks");
  if (nb < 1) tk.fail("the number of blocks must be >= 1, found " + std::to_string(nb));
  tk.skip_rest_of_line();
  // The block sizes and the costs must each be on one line (as CSDP and SDPA read them): a short
  // line is refused, naming it, instead of being completed from the next line (which used to take
  // the first entry "matno blkno i j value" as the missing costs).
  const auto sizes = tk.next_line_tokens();
  const long sizes_line = tk.lineno();
  for (long k = 0; k < nb; ++k) {
    if (k >= static_cast<long>(sizes.size())) {
      if (tk.at_end()) tk.fail("unexpected end of file, expected the size of block " + std::to_string(k + 1));
      tk.fail_at(sizes_line, "expected " + std::to_string(nb) + " block sizes on this line, found " +
                                 std::to_string(sizes.size()) + " (the list must not continue on the next line)");
    }
    const long s = tk.parse_int(sizes[static_cast<std::size_t>(k)], "the size of block " + std::to_string(k + 1));
    if (s == 0) tk.fail_at(sizes_line, "block " + std::to_string(k + 1) + " has size 0 (expected nonzero)");
    // Limits (sdpa_io.hpp): a dense block's n x n storage must be possible at all.
    if (s > 0 && s > max_dense_block_size)
      tk.fail_at(sizes_line, "block " + std::to_string(k + 1) + " has size " + std::to_string(s) +
                                 ", above the limit " + std::to_string(max_dense_block_size) + " for a dense block");
    if (s < 0 && s < -max_diagonal_block_size)  // also keeps -s from overflowing
      tk.fail_at(sizes_line, "block " + std::to_string(k + 1) + " has size " + std::to_string(s) +
                                 ", above the limit " + std::to_string(max_diagonal_block_size) +
                                 " for a diagonal (LP) block");
    p.blocks.push_back({s < 0 ? BlockKind::Diagonal : BlockKind::Dense, s < 0 ? -s : s});
  }
  // c is read from its line before anything of size m is allocated: m is then bounded by the data
  // present.
  const auto costs = m > 0 ? tk.next_line_tokens() : std::vector<std::string>{};
  const long costs_line = tk.lineno();
  std::vector<double> c;
  for (long i = 0; i < m; ++i) {
    if (i >= static_cast<long>(costs.size())) {
      if (tk.at_end()) tk.fail("unexpected end of file, expected c_" + std::to_string(i + 1));
      tk.fail_at(costs_line, "expected m = " + std::to_string(m) + " costs c_1..c_m on this line, found " +
                                 std::to_string(costs.size()) + " (the costs must not continue on the next line)");
    }
    c.push_back(tk.parse_double(costs[static_cast<std::size_t>(i)], "c_" + std::to_string(i + 1)));
    // the magnitude limit of Problem::validate (max_abs_value), here with the line
    if (std::abs(c.back()) > max_abs_value)
      tk.fail_at(costs_line, "c_" + std::to_string(i + 1) + " = " + costs[static_cast<std::size_t>(i)] +
                                 Problem::too_large_note());
  }
  p.resize_variables(m);
  for (long i = 0; i < m; ++i) p.c(i) = c[static_cast<std::size_t>(i)];

  for (;;) {
    const auto toks = tk.next_line_tokens();
    if (toks.empty()) break;
    // exactly five fields: a sixth is refused (CSDP's reader would take it as the next entry's
    // matno and misread the rest of the file)
    if (toks.size() != 5)
      tk.fail("expected an entry 'matno blkno i j value', found " + std::to_string(toks.size()) +
              " field(s)");
    const long mat = tk.parse_int(toks[0], "a matrix number");
    const long blk = tk.parse_int(toks[1], "a block number");
    long i = tk.parse_int(toks[2], "a row index");
    long j = tk.parse_int(toks[3], "a column index");
    const double v = tk.parse_double(toks[4], "an entry value");
    if (mat < 0 || mat > m)
      tk.fail("matrix number must lie in [0, " + std::to_string(m) + "], found " +
              std::to_string(mat));
    if (blk < 1 || blk > nb)
      tk.fail("block number must lie in [1, " + std::to_string(nb) + "], found " +
              std::to_string(blk));
    const auto& b = p.blocks[static_cast<std::size_t>(blk - 1)];
    if (i < 1 || i > b.size || j < 1 || j > b.size)
      tk.fail("indices (" + std::to_string(i) + ", " + std::to_string(j) + ") must lie in [1, " +
              std::to_string(b.size) + "] for block " + std::to_string(blk));
    if (b.kind == BlockKind::Diagonal && i != j)
      tk.fail("off-diagonal entry (" + std::to_string(i) + ", " + std::to_string(j) +
              ") in diagonal (LP) block " + std::to_string(blk));
    if (m > 0 && std::abs(v) > max_abs_value)  // Problem::validate's limit, here with the line (m = 0 is exempt)
      tk.fail("entry value " + toks[4] + " of F_" + std::to_string(mat) + Problem::too_large_note());
    if (i > j) std::swap(i, j);
    p.F[static_cast<std::size_t>(mat)].push_back({blk - 1, i - 1, j - 1, v});
  }
  // A constraint matrix F_i without a nonzero entry is refused, as CSDP refuses it ("Constraint i
  // is empty"): such a file is almost always truncated or misnumbered, and the SDP it would state
  // is degenerate (F_i = 0 with c_i != 0: (D) has no feasible Y; c_i = 0: x_i is free and
  // irrelevant), docs/sdp.md.
  for (long i = 1; i <= m; ++i) {
    const auto& Fi = p.F[static_cast<std::size_t>(i)];
    const bool empty = std::none_of(Fi.begin(), Fi.end(), [](const Entry& e) { return e.value != 0.0; });
    if (empty)
      tk.fail("constraint " + std::to_string(i) + ": expected at least one nonzero entry of F_" + std::to_string(i) +
              ", found " + (Fi.empty() ? std::string("none") : std::to_string(Fi.size()) + " zero entries") +
              " (checked at the end of the file)");
  }
  p.validate();
  return p;
}

Problem read_sdpa(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw parse_error(path.string() + ": cannot open file for reading");
  return parse_sdpa(in, path.string());
}

void write_sdpa(const Problem& problem, std::ostream& out) {
  problem.validate();
  const auto old_prec = out.precision();
  out << std::setprecision(17);
  out << problem.num_variables() << "\n" << problem.num_blocks() << "\n";
  for (std::size_t k = 0; k < problem.blocks.size(); ++k) {
    const auto& b = problem.blocks[k];
    out << (k ? " " : "") << (b.kind == BlockKind::Diagonal ? -b.size : b.size);
  }
  out << "\n";
  for (Index i = 0; i < problem.num_variables(); ++i) out << (i ? " " : "") << problem.c(i);
  out << "\n";
  for (std::size_t i = 0; i < problem.F.size(); ++i)
    for (const auto& e : problem.F[i])
      out << i << " " << e.block + 1 << " " << e.row + 1 << " " << e.col + 1 << " " << e.value
          << "\n";
  out.precision(old_prec);
}

void write_sdpa(const Problem& problem, const std::filesystem::path& path) {
  std::ofstream out(path);
  if (!out) throw invalid_input("write_sdpa: cannot open '" + path.string() + "' for writing");
  write_sdpa(problem, out);
  if (!out) throw invalid_input("write_sdpa: writing '" + path.string() + "' failed");
}

void write_solution(const Problem& problem, const Vec& x, const BlockMatrix& X,
                    const BlockMatrix& Y, std::ostream& out) {
  const auto old_prec = out.precision();
  out << std::setprecision(17);
  for (Index i = 0; i < x.size(); ++i) out << (i ? " " : "") << x(i);
  out << "\n";
  const BlockMatrix* mats[2] = {&X, &Y};
  for (int w = 0; w < 2; ++w)
    for (std::size_t k = 0; k < problem.blocks.size(); ++k) {
      const auto& B = mats[w]->blocks[k];
      if (problem.blocks[k].kind == BlockKind::Diagonal) {
        for (Index r = 0; r < B.rows(); ++r)
          if (B(r, 0) != 0.0) out << w + 1 << " " << k + 1 << " " << r + 1 << " " << r + 1 << " " << B(r, 0) << "\n";
      } else {
        for (Index r = 0; r < B.rows(); ++r)
          for (Index s = r; s < B.cols(); ++s)
            if (B(r, s) != 0.0)
              out << w + 1 << " " << k + 1 << " " << r + 1 << " " << s + 1 << " " << B(r, s) << "\n";
      }
    }
  out.precision(old_prec);
}

SolutionFile parse_solution(const Problem& problem, std::istream& in, const std::string& source) {
  problem.validate();
  Tokenizer tk(in, source);
  tk.skip_leading_comments();
  const long m = static_cast<long>(problem.num_variables());
  const long nb = static_cast<long>(problem.num_blocks());
  SolutionFile sol;
  sol.x = Vec::Zero(m);
  // x on its own line (as write_solution and CSDP write it): a short line is refused, naming it
  if (m > 0) {
    const auto xs = tk.next_line_tokens();
    const long x_line = tk.lineno();
    if (xs.empty()) tk.fail("unexpected end of file, expected x_1 .. x_" + std::to_string(m) + " on one line");
    if (static_cast<long>(xs.size()) != m)
      tk.fail_at(x_line, "expected the m = " + std::to_string(m) + " entries of x on this line, found " +
                             std::to_string(xs.size()));
    for (long i = 0; i < m; ++i) {
      const auto& tok = xs[static_cast<std::size_t>(i)];
      sol.x(i) = tk.parse_double(tok, "x_" + std::to_string(i + 1));
      if (std::abs(sol.x(i)) > max_abs_value)
        tk.fail_at(x_line, "x_" + std::to_string(i + 1) + " = " + tok + Problem::too_large_note());
    }
  }
  sol.X = BlockMatrix::zeros(problem.blocks);
  sol.Y = BlockMatrix::zeros(problem.blocks);
  // each position once: a bit per position of the upper triangle (1/8 byte per entry of X and Y)
  std::vector<std::vector<bool>> seen(2 * static_cast<std::size_t>(nb));
  const auto position = [&](long w, long blk, long i, long j) -> std::vector<bool>::reference {
    const auto& b = problem.blocks[static_cast<std::size_t>(blk - 1)];
    auto& bits = seen[2 * static_cast<std::size_t>(blk - 1) + static_cast<std::size_t>(w - 1)];
    if (bits.empty())
      bits.resize(b.kind == BlockKind::Diagonal ? static_cast<std::size_t>(b.size)
                                                : static_cast<std::size_t>(b.size) * static_cast<std::size_t>(b.size + 1) / 2);
    // (1-based i <= j; column-major upper triangle)
    const auto at = b.kind == BlockKind::Diagonal
                        ? static_cast<std::size_t>(i - 1)
                        : static_cast<std::size_t>(j - 1) * static_cast<std::size_t>(j) / 2 + static_cast<std::size_t>(i - 1);
    return bits[at];
  };
  for (;;) {
    const auto toks = tk.next_line_tokens();
    if (toks.empty()) break;
    if (toks.size() != 5)
      tk.fail("expected an entry 'matrix block i j value' (matrix 1 = X, 2 = Y), found " +
              std::to_string(toks.size()) + " field(s)");
    const long w = tk.parse_int(toks[0], "a matrix number (1 = X, 2 = Y)");
    const long blk = tk.parse_int(toks[1], "a block number");
    long i = tk.parse_int(toks[2], "a row index");
    long j = tk.parse_int(toks[3], "a column index");
    const double v = tk.parse_double(toks[4], "an entry value");
    if (w != 1 && w != 2) tk.fail("matrix number must be 1 (X) or 2 (Y), found " + std::to_string(w));
    if (blk < 1 || blk > nb)
      tk.fail("block number must lie in [1, " + std::to_string(nb) + "], found " + std::to_string(blk));
    const auto& b = problem.blocks[static_cast<std::size_t>(blk - 1)];
    if (i < 1 || i > b.size || j < 1 || j > b.size)
      tk.fail("indices (" + std::to_string(i) + ", " + std::to_string(j) + ") must lie in [1, " +
              std::to_string(b.size) + "] for block " + std::to_string(blk));
    if (b.kind == BlockKind::Diagonal && i != j)
      tk.fail("off-diagonal entry (" + std::to_string(i) + ", " + std::to_string(j) + ") in diagonal (LP) block " +
              std::to_string(blk));
    if (std::abs(v) > max_abs_value) tk.fail("entry value " + toks[4] + Problem::too_large_note());
    if (i > j) std::swap(i, j);
    auto bit = position(w, blk, i, j);
    if (bit)
      tk.fail("entry (" + std::to_string(i) + ", " + std::to_string(j) + ") of " + (w == 1 ? "X" : "Y") + " block " +
              std::to_string(blk) + " is given twice (on this line and an earlier one)");
    bit = true;
    if (w == 1) sol.has_X = true;
    Mat& B = (w == 1 ? sol.X : sol.Y).blocks[static_cast<std::size_t>(blk - 1)];
    if (b.kind == BlockKind::Diagonal) {
      B(i - 1, 0) = v;
    } else {
      B(i - 1, j - 1) = v;
      B(j - 1, i - 1) = v;
    }
  }
  return sol;
}

SolutionFile read_solution(const Problem& problem, const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw parse_error(path.string() + ": cannot open file for reading");
  return parse_solution(problem, in, path.string());
}

}  // namespace coevo::sdp
