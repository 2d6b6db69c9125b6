// The initial point of the IPM (detail/ipm.hpp), after CSDP's initsoln: x = 0,
// Y = 10 alpha I, X = 10 beta I, alpha = n max_i (1 + |c_i|) / (1 + ||F_i||_F),
// beta = (1 + max(max_i ||F_i||_F, ||F_0||_F)) / sqrt(n), each scaled by start_Y / start_X (the
// restart of Solver::solve() raises them); IpmPolicy::Start::Given: X = start_X I, Y = start_Y I.
#pragma once
#include "coevo/sdp/detail/ipm.hpp"

namespace coevo::sdp::detail {

template <class Scalar>
void Ipm<Scalar>::initial_point(Scalar& alpha, Scalar& beta) {
  Ipm& w = *this;
  const Scalar n = static_cast<Scalar>(std::max<Index>(w.ntot, 1));
  alpha = 0.0;
  {
    // ||F_i||_F per constraint
    Vec fn = Vec::Zero(w.m);
    for (const auto& D : w.dense)
      for (const auto& t : D.terms)
        for (std::size_t e = 0; e < t.v.size(); ++e)
          fn(t.con - 1) += (t.r[e] == t.s[e] ? 1.0 : 2.0) * sq(t.v[e]);
    for (const auto& L : w.lp)
      for (const auto& list : L.at)
        for (const auto& [i, v] : list) fn(i) += sq(v);
    for (Index i = 0; i < w.m; ++i)
      alpha = std::max(alpha, (1.0 + std::abs(w.c(i))) / (1.0 + std::sqrt(fn(i))));
    alpha *= n;
    if (w.m == 0) alpha = 1.0;
  }
  beta = (1.0 + std::max(w.max_norm_F, w.norm_F0)) / std::sqrt(n);
  if (w.policy.start != IpmPolicy::Start::Csdp) alpha = beta = Scalar(1) / Scalar(10);  // X0 = start_X I, Y0 = start_Y I
  w.x.setZero();
  for (std::size_t k = 0; k < w.spec.size(); ++k) {
    if (w.spec[k].kind == BlockKind::Dense) {
      w.X.blocks[k].setIdentity();
      w.Y.blocks[k].setIdentity();
    } else {
      w.X.blocks[k].setOnes();
      w.Y.blocks[k].setOnes();
    }
    w.X.blocks[k] *= 10.0 * beta * w.start_X;
    w.Y.blocks[k] *= 10.0 * alpha * w.start_Y;
    if (w.policy.start == IpmPolicy::Start::Warm) {
      w.X.blocks[k] = w.warm_X.blocks[k].template cast<Scalar>();
      w.Y.blocks[k] = w.warm_Y.blocks[k].template cast<Scalar>();
    }
  }
  if (w.policy.start == IpmPolicy::Start::Warm) w.x = w.warm_x.template cast<Scalar>();
}

}  // namespace coevo::sdp::detail
