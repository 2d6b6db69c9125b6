// Internals of the orthogonal NT polish (detail/polish.hpp): the data per block, the NT scaling,
// B' and the scaled step lengths; defined in src/sdp/polish_data.cpp.
#pragma once
#include <string>
#include <vector>

#include "coevo/sdp/detail/format.hpp"
#include "coevo/sdp/problem.hpp"

namespace coevo::sdp::detail::polish {

// F_i restricted to one block. Dense: the support idx (sorted block indices) and F_i(idx, idx);
// when a few "hub" indices cover every nonzero (a vertex cover of its sparsity graph, greedy),
// also the form F = sum_h (e_h u_h' + u_h e_h') with U = [u_h] (q x H) over the support, which
// makes G^{-1} F G^{-T} = Gh Z' + Z Gh' (Gh = G^{-1} e_h, Z = G^{-1} U) a product of rank 2H.
// Diagonal: positions idx and values val.
struct Part {
  Index block = 0;
  std::vector<Index> idx;
  Mat sub;
  bool hub_form = false;
  std::vector<Index> hubs;  // local indices into idx
  Mat U;
  Vec val;
};

struct Data {
  std::vector<BlockSpec> blocks;
  std::vector<Index> offset;  // first row of each block in B' (svec order: column-major upper triangle)
  Index D = 0;
  Index n = 0;
  std::vector<std::vector<Part>> F;  // per matrix 0..m
};

// The NT scaling of one iterate: per block the scaled point lambda (the diagonal of
// G^{-1} X G^{-T} = G' Y G) and Gi = G^{-1} = S^{-1/2} U' R' (dense; X = L L', Y = R R',
// R'L = U S V'), or (y / x)^{1/4} per position (diagonal blocks, G = w^{1/2}, w = sqrt(x / y)).
struct Scaling {
  std::vector<Vec> lam;
  std::vector<Mat> Gi;
};

inline constexpr double kSqrt2 = 1.4142135623730951;

Index svec_size(const BlockSpec& b);
Data gather(const Problem& p);
BlockMatrix zeros_like(const Data& d);
BlockMatrix slack_of(const Data& d, const Vec& x);          // sum x_i F_i - F_0
double dot(const Data& d, std::size_t i, const BlockMatrix& Y);  // <F_i, Y>
// Positive definiteness by Cholesky (dense) or signs (diagonal); the Cholesky factors when asked.
bool positive_definite(const Data& d, const BlockMatrix& Z, std::vector<Mat>* factors = nullptr);
bool nt_scaling(const Data& d, const BlockMatrix& X, const BlockMatrix& Y, Scaling& sc);
// Column i of B' = svec(G^{-1} F_i G^{-T}) (sqrt(2) on off-diagonal entries).
void b_column(const Data& d, const Scaling& sc, std::size_t i, Eigen::Ref<Vec> col);
Mat smat(const Vec& v, Index o, Index nk);
// dY = G^{-T} smat(v) G^{-1} per block.
BlockMatrix unscale_dual(const Data& d, const Scaling& sc, const Vec& v);
// Largest alpha with lambda + alpha smat(dz) positive semidefinite over all blocks (inf if any).
double max_step(const Data& d, const Scaling& sc, const Vec& dz);

}  // namespace coevo::sdp::detail::polish
