// SDPA-form semidefinite program over a block-diagonal space (docs/sdp.md).
//
//   (P)  min  c^T x        s.t.  X = sum_{i=1}^m x_i F_i - F_0  ⪰ 0
//   (D)  max  <F_0, Y>     s.t.  <F_i, Y> = c_i  (i = 1..m),   Y ⪰ 0
//
// Every matrix is block diagonal with the same block structure: dense symmetric SDP blocks and
// diagonal (LP) blocks. The constraint matrices F_0..F_m are stored sparse, as lists of upper
// triangular entries (block, row, col, value), which is how LMI coefficient matrices arrive.
// All indices in this API are 0-based; the SDPA file format is 1-based (sdpa_io.hpp converts).
#pragma once
#include <charconv>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "coevo/core/errors.hpp"
#include "coevo/core/types.hpp"

namespace coevo::sdp {

/// A dense symmetric SDP block, or a diagonal block (n scalar LP cone constraints).
enum class BlockKind { Dense, Diagonal };

struct BlockSpec {
  BlockKind kind = BlockKind::Dense;
  Index size = 0;  ///< n: the block is n x n (Dense) or holds n diagonal entries (Diagonal)
  bool operator==(const BlockSpec&) const = default;
};

/// One stored entry of a constraint matrix: value at (row, col) and (col, row) of `block`.
/// Stored with row <= col. Repeated entries of the same position are summed.
struct Entry {
  Index block = 0;
  Index row = 0;
  Index col = 0;
  double value = 0.0;
  bool operator==(const Entry&) const = default;
};

/// One term w (v_a v_b' + v_b v_a') / 2 of a factored constraint matrix (BlockFactors).
struct FactorTerm {
  Index a = 0;
  Index b = 0;
  double weight = 0.0;
  bool operator==(const FactorTerm&) const = default;
};

/// Optional structure of one dense block: every F_i (i >= 1) restricted to it is a short sum of
/// symmetrised outer products of vectors from one pool V,
///   F_i|block = sum_{(a, b, w) in terms[i]} w (v_a v_b' + v_b v_a') / 2.
/// LMIs compiled from congruences L'XR (lmi::Model) have this shape with a few terms per F_i;
/// the solver then forms the Schur matrix from V'YV and V'X^{-1}V. It is a description of the
/// entries, not extra data: Solver::setup checks that it reproduces them, and write_sdpa ignores it.
/// It may leave out some F_i (`unfactored`, e.g. the few long ones of a reduced QAP): their pairs
/// use the entries (the classic kernels), the pairs of two described F_i the factors.
struct BlockFactors {
  Index block = 0;
  SpMat V;                                     ///< n x r: the pool of vectors
  std::vector<std::vector<FactorTerm>> terms;  ///< per matrix index 0..m (terms[0], F_0, unused)
  std::vector<Index> unfactored;               ///< matrix indices i in 1..m not described (terms[i] empty)
};

/// Largest magnitude of a c_i or of an entry of F_0..F_m accepted when m >= 1 (docs/sdp.md, "Extreme
/// data"): the interior-point method forms products of entries (the Schur matrix <F_i, Y F_j X^{-1}>,
/// squared norms), which overflow double beyond ~1.3e154. A problem with m = 0 is exempt: it has no
/// iterations (feasible iff -F_0 ⪰ 0, decided by eigenvalues, detail/trivial_problems.hpp).
inline constexpr double max_abs_value = 1e150;

/// The problem data. A plain data type: fill it with add_block / resize_variables (or
/// add_variable) / add_entry, or assign the members directly, then call validate().
///
///   coevo::sdp::Problem p;
///   const auto b = p.add_block(coevo::sdp::BlockKind::Dense, 2);
///   const auto i = p.add_variable(1.0);        // x_1 with c_1 = 1, returns matrix index 1
///   p.add_entry(i, b, 0, 0, 1.0);              // F_1 = diag(1, 1)
///   p.add_entry(i, b, 1, 1, 1.0);
///   p.add_entry(0, b, 0, 1, 1.0);              // F_0 = [0 1; 1 0]
///   p.validate();                              // throws coevo::invalid_input naming the entry
struct Problem {
  std::vector<BlockSpec> blocks;          ///< the block structure
  Vec c;                                  ///< objective of (P), size m
  std::vector<std::vector<Entry>> F{{}};  ///< F[0] = F_0, F[i] = F_i for i = 1..m (size m + 1)
  std::vector<BlockFactors> factors;      ///< optional structure of some dense blocks (see above)

  /// m, the number of scalar variables x_i (= number of equality constraints of (D)).
  [[nodiscard]] Index num_variables() const noexcept { return c.size(); }
  [[nodiscard]] Index num_blocks() const noexcept { return static_cast<Index>(blocks.size()); }

  /// Appends a block and returns its 0-based index.
  Index add_block(BlockKind kind, Index size) {
    if (size < 1)
      throw invalid_input("Problem::add_block: size must be >= 1, got " + std::to_string(size));
    blocks.push_back({kind, size});
    return num_blocks() - 1;
  }

  /// Sets m; new c_i are 0 and new F_i empty; existing data of kept indices stay.
  void resize_variables(Index m) {
    if (m < 0)
      throw invalid_input("Problem::resize_variables: m must be >= 0, got " + std::to_string(m));
    const Index old = c.size();
    c.conservativeResize(m);
    for (Index i = old; i < m; ++i) c(i) = 0.0;
    F.resize(static_cast<std::size_t>(m + 1));
  }

  /// Appends a variable x_{m+1} with objective coefficient c_value; returns its matrix index
  /// (the i of F_i, which is 1-based because F_0 is index 0).
  Index add_variable(double c_value = 0.0) {
    resize_variables(num_variables() + 1);
    c(num_variables() - 1) = c_value;
    return num_variables();
  }

  /// Adds `value` at (row, col) and (col, row) of block `block` of F_matrix (matrix 0 is F_0).
  /// Off-diagonal entries of a diagonal block are rejected. Throws coevo::invalid_input.
  void add_entry(Index matrix, Index block, Index row, Index col, double value) {
    if (matrix < 0 || matrix > num_variables())
      throw invalid_input("Problem::add_entry: matrix index must lie in [0, " +
                          std::to_string(num_variables()) + "], got " + std::to_string(matrix));
    if (row > col) std::swap(row, col);
    check_entry(matrix, {block, row, col, value});
    F[static_cast<std::size_t>(matrix)].push_back({block, row, col, value});
  }

  /// Sum over blocks of the block dimension (the "n" of mu = <X, Y> / n).
  [[nodiscard]] Index total_dimension() const noexcept {
    Index n = 0;
    for (const auto& b : blocks) n += b.size;
    return n;
  }

  /// Throws coevo::invalid_input naming the first bad block, matrix or entry.
  void validate() const {
    if (blocks.empty()) throw invalid_input("Problem: no blocks (expected at least one)");
    for (std::size_t k = 0; k < blocks.size(); ++k)
      if (blocks[k].size < 1)
        throw invalid_input("Problem: block " + std::to_string(k) + " has size " +
                            std::to_string(blocks[k].size) + " (expected >= 1)");
    if (static_cast<Index>(F.size()) != num_variables() + 1)
      throw invalid_input("Problem: F has " + std::to_string(F.size()) +
                          " matrices, expected m + 1 = " + std::to_string(num_variables() + 1));
    for (Index i = 0; i < num_variables(); ++i) {
      if (!std::isfinite(c(i)))
        throw invalid_input("Problem: c_" + std::to_string(i + 1) + " is not finite");
      if (std::abs(c(i)) > max_abs_value)
        throw invalid_input("Problem: c_" + std::to_string(i + 1) + " = " + format_value(c(i)) + too_large_note());
    }
    for (std::size_t i = 0; i < F.size(); ++i)
      for (const auto& e : F[i]) {
        check_entry(static_cast<Index>(i), e);
        if (num_variables() > 0 && std::abs(e.value) > max_abs_value)
          throw invalid_input(entry_name(static_cast<Index>(i), e) + " = " + format_value(e.value) + too_large_note());
      }
    for (std::size_t f = 0; f < factors.size(); ++f) {
      const auto& bf = factors[f];
      const std::string where = "Problem: factors[" + std::to_string(f) + "]";
      if (bf.block < 0 || bf.block >= num_blocks() ||
          blocks[static_cast<std::size_t>(bf.block)].kind != BlockKind::Dense)
        throw invalid_input(where + ": block " + std::to_string(bf.block) + " is not a dense block");
      if (bf.V.rows() != blocks[static_cast<std::size_t>(bf.block)].size)
        throw invalid_input(where + ": V has " + std::to_string(bf.V.rows()) + " rows, expected the block size " +
                            std::to_string(blocks[static_cast<std::size_t>(bf.block)].size));
      if (static_cast<Index>(bf.terms.size()) != num_variables() + 1)
        throw invalid_input(where + ": terms has " + std::to_string(bf.terms.size()) +
                            " lists, expected m + 1 = " + std::to_string(num_variables() + 1));
      for (std::size_t i = 0; i < bf.terms.size(); ++i)
        for (const auto& t : bf.terms[i])
          if (t.a < 0 || t.b < 0 || t.a >= bf.V.cols() || t.b >= bf.V.cols() || !std::isfinite(t.weight))
            throw invalid_input(where + ": a term of F_" + std::to_string(i) + " refers to vector (" +
                                std::to_string(t.a) + ", " + std::to_string(t.b) + ") of " +
                                std::to_string(bf.V.cols()) + " or has a non-finite weight");
      for (const Index i : bf.unfactored)
        if (i < 1 || i > num_variables() || !bf.terms[static_cast<std::size_t>(i)].empty())
          throw invalid_input(where + ": unfactored index " + std::to_string(i) +
                              (i < 1 || i > num_variables() ? " is outside 1.." + std::to_string(num_variables())
                                                            : " has terms (expected none)"));
    }
  }

  /// The note of the magnitude limit (max_abs_value), shared by validate() and the SDPA reader:
  /// why a value is refused and what to do.
  static std::string too_large_note() {
    return ": |value| above " + format_value(max_abs_value) +
           ", the largest magnitude the interior-point method accepts (products of entries overflow "
           "double beyond ~1e154); rescale the problem: divide a constraint F_i and its c_i, or c and "
           "F_0, or a row and column of a block in every F_i, by a power of 10";
  }
  /// The shortest text that reads back as v (std::to_chars).
  static std::string format_value(double v) {
    char buf[32];
    const auto res = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, res.ptr);
  }

 private:
  static std::string entry_name(Index matrix, const Entry& e) {
    return "Problem: F_" + std::to_string(matrix) + " entry (block " + std::to_string(e.block) + ", row " +
           std::to_string(e.row) + ", col " + std::to_string(e.col) + ")";
  }
  void check_entry(Index matrix, const Entry& e) const {
    const auto where = [&] { return entry_name(matrix, e); };
    if (e.block < 0 || e.block >= num_blocks())
      throw invalid_input(where() + ": block index must lie in [0, " +
                          std::to_string(num_blocks() - 1) + "]");
    const auto& b = blocks[static_cast<std::size_t>(e.block)];
    if (e.row < 0 || e.col < 0 || e.row >= b.size || e.col >= b.size)
      throw invalid_input(where() + ": indices must lie in [0, " + std::to_string(b.size - 1) +
                          "]");
    if (e.row > e.col) throw invalid_input(where() + ": stored entries need row <= col");
    if (b.kind == BlockKind::Diagonal && e.row != e.col)
      throw invalid_input(where() + ": off-diagonal entry in a diagonal (LP) block");
    if (!std::isfinite(e.value)) throw invalid_input(where() + ": value is not finite");
  }
};

/// A block-diagonal matrix with the structure of a Problem: blocks[k] is n x n for a Dense
/// block and n x 1 (the diagonal) for a Diagonal block.
struct BlockMatrix {
  std::vector<Mat> blocks;

  /// Zero matrix with the structure of `spec`.
  static BlockMatrix zeros(const std::vector<BlockSpec>& spec) {
    BlockMatrix M;
    M.blocks.reserve(spec.size());
    for (const auto& b : spec)
      M.blocks.push_back(b.kind == BlockKind::Dense ? Mat::Zero(b.size, b.size)
                                                    : Mat::Zero(b.size, 1));
    return M;
  }
};

/// sum_i x_i F_i - F_0 (the primal slack X of (P)), or sum_i x_i F_i with include_F0 = false.
inline BlockMatrix primal_slack(const Problem& p, const Vec& x, bool include_F0 = true) {
  BlockMatrix X = BlockMatrix::zeros(p.blocks);
  for (std::size_t i = include_F0 ? 0 : 1; i < p.F.size(); ++i) {
    const double w = i == 0 ? -1.0 : x(static_cast<Index>(i) - 1);
    if (w == 0.0) continue;
    for (const auto& e : p.F[i]) {
      auto& B = X.blocks[static_cast<std::size_t>(e.block)];
      if (p.blocks[static_cast<std::size_t>(e.block)].kind == BlockKind::Diagonal) {
        B(e.row, 0) += w * e.value;
      } else {
        B(e.row, e.col) += w * e.value;
        if (e.row != e.col) B(e.col, e.row) += w * e.value;
      }
    }
  }
  return X;
}

/// <F_i, Y> for matrix index i (0 = F_0), Y with the problem's structure.
inline double inner(const Problem& p, Index i, const BlockMatrix& Y) {
  double s = 0.0;
  for (const auto& e : p.F[static_cast<std::size_t>(i)]) {
    const auto& B = Y.blocks[static_cast<std::size_t>(e.block)];
    if (p.blocks[static_cast<std::size_t>(e.block)].kind == BlockKind::Diagonal)
      s += e.value * B(e.row, 0);
    else
      s += e.row == e.col ? e.value * B(e.row, e.row)
                          : e.value * (B(e.row, e.col) + B(e.col, e.row));
  }
  return s;
}

}  // namespace coevo::sdp

namespace coevo::sdp {

/// The largest and smallest nonzero magnitudes of the data (c and F_0..F_m, entries as stored),
/// with where they are ("c_2", "F_0 (block 1, row 4, col 4)", 1-based as in an SDPA file). A
/// spread largest / smallest far beyond 1 / epsilon (~1e16) is more than double-precision
/// iterations resolve (docs/sdp.md, "Extreme data"): coevo-sdp names it when a run fails.
struct MagnitudeRange {
  double largest = 0.0;
  double smallest = 0.0;  ///< 0 when every value is zero
  std::string largest_at, smallest_at;
  [[nodiscard]] double spread() const noexcept { return smallest > 0.0 ? largest / smallest : 1.0; }
};

inline MagnitudeRange magnitude_range(const Problem& p) {
  MagnitudeRange r;
  const auto see = [&](double v, auto&& where) {
    const double a = std::abs(v);
    if (!(a > 0.0)) return;
    if (a > r.largest) r.largest = a, r.largest_at = where();
    if (r.smallest == 0.0 || a < r.smallest) r.smallest = a, r.smallest_at = where();
  };
  for (Index i = 0; i < p.c.size(); ++i) see(p.c(i), [&] { return "c_" + std::to_string(i + 1); });
  for (std::size_t i = 0; i < p.F.size(); ++i)
    for (const auto& e : p.F[i])
      see(e.value, [&] {
        return "F_" + std::to_string(i) + " (block " + std::to_string(e.block + 1) + ", row " + std::to_string(e.row + 1) +
               ", col " + std::to_string(e.col + 1) + ")";
      });
  return r;
}

}  // namespace coevo::sdp
