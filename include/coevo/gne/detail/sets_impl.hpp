// The projections of gne/sets.hpp in any scalar S (included at the bottom of sets.hpp): the
// sets' data are double and exact in S; the arithmetic is S. The double members of the sets
// call these with S = double; gne::project(Y, z, out) calls them with the game's scalar.
#pragma once
#include <algorithm>
#include <functional>
#include <type_traits>
#include <variant>
#include <vector>

#include "coevo/core/errors.hpp"

namespace coevo::gne::detail {

template <typename S>
using CRefX = Eigen::Ref<const VecX<S>>;
template <typename S>
using RefX = Eigen::Ref<VecX<S>>;

// Projection onto {y >= 0, 1'y = b}: y = max(z - t, 0) with t chosen so that the sum is b
// (sort-based threshold, Held-Wolfe-Crowder 1974).
template <typename S>
void project_simplex(const CRefX<S>& z, S b, RefX<S> out) {
  const Index n = z.size();
  std::vector<S> s(z.data(), z.data() + n);
  std::sort(s.begin(), s.end(), std::greater<>());
  S cumsum = 0, t = 0;
  for (Index k = 0; k < n; ++k) {
    cumsum += s[static_cast<std::size_t>(k)];
    const S tk = (cumsum - b) / static_cast<S>(k + 1);
    if (k + 1 == n || s[static_cast<std::size_t>(k + 1)] <= tk) {
      t = tk;
      break;
    }
  }
  out = (z.array() - t).cwiseMax(S(0)).matrix();
}

template <typename S>
void project_onto(const Box& B, const CRefX<S>& z, RefX<S> out) {
  out = z.cwiseMax(B.lower.template cast<S>()).cwiseMin(B.upper.template cast<S>());
}
template <typename S>
void project_onto(const Orthant&, const CRefX<S>& z, RefX<S> out) {
  out = z.cwiseMax(S(0));
}
template <typename S>
void project_onto(const Simplex& D, const CRefX<S>& z, RefX<S> out) {
  project_simplex<S>(z, static_cast<S>(D.b), out);
}
template <typename S>
void project_onto(const BudgetSet& D, const CRefX<S>& z, RefX<S> out) {
  out = z.cwiseMax(S(0));
  if (out.sum() > static_cast<S>(D.b)) project_simplex<S>(z, static_cast<S>(D.b), out);
}
template <typename S>
void project_onto(const Ball& D, const CRefX<S>& z, RefX<S> out) {
  const VecX<S> c = D.center.template cast<S>();
  const S dist = (z - c).norm(), r = static_cast<S>(D.radius);
  if (dist <= r) out = z;
  else out = c + (r / dist) * (z - c);
}
template <typename S>
void project_onto(const Halfspace& D, const CRefX<S>& z, RefX<S> out) {
  const VecX<S> a = D.a.template cast<S>();
  const S viol = a.dot(z) - static_cast<S>(D.b);
  if (viol <= 0) out = z;
  else out = z - (viol / a.squaredNorm()) * a;
}
template <typename S>
void project_onto(const ConvexSet& D, const CRefX<S>& z, RefX<S> out) {
  if constexpr (std::is_same_v<S, double>) D.project(z, out);
  else
    throw invalid_input("ConvexSet: its projection is an Ipopt NLP, available in double only (got a game in another scalar)");
}

}  // namespace coevo::gne::detail

namespace coevo::gne {

template <typename S>
void project(const ProductSet& Y, const VecX<S>& z, VecX<S>& out) {
  out.resize(z.size());
  for (Index k = 0; k < Y.num_blocks(); ++k) {
    const Index o = Y.offset(k), n = gne::dimension(Y.block(k));
    std::visit([&](const auto& s) { detail::project_onto<S>(s, z.segment(o, n), out.segment(o, n)); }, Y.block(k));
  }
}

}  // namespace coevo::gne

namespace coevo::gne {
// compiled once in src/gne/sets.cpp
extern template void project<double>(const ProductSet&, const Vec&, Vec&);
extern template void project<long double>(const ProductSet&, const VecX<long double>&, VecX<long double>&);
}  // namespace coevo::gne
