// The diagonal rescaling of Solver::solve()'s fallback (detail/rescale.hpp).
#include "coevo/sdp/detail/rescale.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace coevo::sdp::detail {

Scaling make_scaling(const Problem& p) {
  Scaling sc;
  const Index m = p.num_variables();
  sc.d.resize(p.blocks.size());
  for (std::size_t k = 0; k < p.blocks.size(); ++k) sc.d[k] = Vec::Zero(p.blocks[k].size);
  for (std::size_t i = 1; i < p.F.size(); ++i)
    for (const Entry& e : p.F[i]) {
      Vec& dk = sc.d[static_cast<std::size_t>(e.block)];
      dk(e.row) = std::max(dk(e.row), std::abs(e.value));
      dk(e.col) = std::max(dk(e.col), std::abs(e.value));
    }
  for (auto& dk : sc.d)
    for (Index j = 0; j < dk.size(); ++j) dk(j) = dk(j) > 0.0 ? 1.0 / std::sqrt(dk(j)) : 1.0;
  sc.scaled = p;
  for (auto& list : sc.scaled.F)
    for (Entry& e : list) {
      const Vec& dk = sc.d[static_cast<std::size_t>(e.block)];
      e.value *= dk(e.row) * dk(e.col);
    }
  sc.s = Vec::Ones(m);
  for (Index i = 0; i < m; ++i) {
    double f2 = 0.0;
    for (const Entry& e : sc.scaled.F[static_cast<std::size_t>(i + 1)]) f2 += (e.row == e.col ? 1.0 : 2.0) * e.value * e.value;
    if (f2 > 0.0) sc.s(i) = 1.0 / std::sqrt(f2);
    for (Entry& e : sc.scaled.F[static_cast<std::size_t>(i + 1)]) e.value *= sc.s(i);
    sc.scaled.c(i) *= sc.s(i);
  }
  sc.scaled.factors.clear();  // a description of the unscaled F_i
  double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
  for (const auto& dk : sc.d)
    for (Index j = 0; j < dk.size(); ++j) {
      lo = std::min(lo, dk(j) * dk(j));
      hi = std::max(hi, dk(j) * dk(j));
    }
  for (Index i = 0; i < m; ++i) {
    lo = std::min(lo, sc.s(i));
    hi = std::max(hi, sc.s(i));
  }
  sc.spread = hi > 0.0 && lo > 0.0 ? hi / lo : 1.0;
  return sc;
}

void congruence(const std::vector<BlockSpec>& blocks, const Scaling& sc, bool inverse, BlockMatrix& B) {
  for (std::size_t k = 0; k < blocks.size(); ++k) {
    const Vec f = inverse ? Vec(sc.d[k].cwiseInverse()) : sc.d[k];
    if (blocks[k].kind == BlockKind::Dense)
      B.blocks[k] = f.asDiagonal() * B.blocks[k] * f.asDiagonal();
    else
      B.blocks[k].col(0) = B.blocks[k].col(0).cwiseProduct(f).cwiseProduct(f);
  }
}

}  // namespace coevo::sdp::detail
