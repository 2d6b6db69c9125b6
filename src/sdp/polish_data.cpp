// Internals of the orthogonal NT polish (detail/polish_data.hpp).
#include "coevo/sdp/detail/polish_data.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <utility>

namespace coevo::sdp::detail::polish {




Index svec_size(const BlockSpec& b) { return b.kind == BlockKind::Dense ? b.size * (b.size + 1) / 2 : b.size; }

static Part dense_part(Index block, Index nk, const std::vector<const Entry*>& list) {
  Part part;
  part.block = block;
  for (const Entry* e : list) {
    part.idx.push_back(e->row);
    part.idx.push_back(e->col);
  }
  std::sort(part.idx.begin(), part.idx.end());
  part.idx.erase(std::unique(part.idx.begin(), part.idx.end()), part.idx.end());
  const auto q = static_cast<Index>(part.idx.size());
  auto loc = [&](Index r) { return static_cast<Index>(std::lower_bound(part.idx.begin(), part.idx.end(), r) - part.idx.begin()); };
  part.sub = Mat::Zero(q, q);
  for (const Entry* e : list) {
    const Index a = loc(e->row), b = loc(e->col);
    part.sub(a, b) += e->value;
    if (a != b) part.sub(b, a) += e->value;
  }
  // Greedy vertex cover of the nonzeros (upper triangle of sub).
  std::vector<std::pair<Index, Index>> nz;
  for (Index b = 0; b < q; ++b)
    for (Index a = 0; a <= b; ++a)
      if (part.sub(a, b) != 0.0) nz.emplace_back(a, b);
  std::vector<char> covered(nz.size(), 0);
  std::vector<Index> hubs;
  std::vector<std::vector<std::size_t>> owned;
  std::size_t left = nz.size();
  while (left > 0) {
    std::vector<Index> degree(static_cast<std::size_t>(q), 0);
    for (std::size_t t = 0; t < nz.size(); ++t)
      if (!covered[t]) {
        ++degree[static_cast<std::size_t>(nz[t].first)];
        if (nz[t].second != nz[t].first) ++degree[static_cast<std::size_t>(nz[t].second)];
      }
    const Index h = static_cast<Index>(std::max_element(degree.begin(), degree.end()) - degree.begin());
    hubs.push_back(h);
    owned.emplace_back();
    for (std::size_t t = 0; t < nz.size(); ++t)
      if (!covered[t] && (nz[t].first == h || nz[t].second == h)) {
        covered[t] = 1;
        owned.back().push_back(t);
        --left;
      }
    if (static_cast<Index>(hubs.size()) * 2 > q) break;  // no gain over the dense product
  }
  const auto nn = static_cast<double>(nk), qq = static_cast<double>(q), H = static_cast<double>(hubs.size());
  if (left == 0 && 2.0 * nn * nn * H + nn * qq * H < 2.0 * nn * qq * qq + 2.0 * nn * nn * qq) {
    part.hub_form = true;
    part.hubs = hubs;
    part.U = Mat::Zero(q, static_cast<Index>(hubs.size()));
    for (std::size_t j = 0; j < hubs.size(); ++j)
      for (const std::size_t t : owned[j]) {
        const auto [a, b] = nz[t];
        const double v = part.sub(a, b);
        const Index other = a == hubs[j] ? b : a;
        part.U(other, static_cast<Index>(j)) += a == b ? 0.5 * v : v;
      }
  }
  return part;
}

Data gather(const Problem& p) {
  Data d;
  d.blocks = p.blocks;
  for (const auto& b : p.blocks) {
    d.offset.push_back(d.D);
    d.D += svec_size(b);
    d.n += b.size;
  }
  d.F.resize(p.F.size());
  for (std::size_t i = 0; i < p.F.size(); ++i) {
    std::vector<std::vector<const Entry*>> per(p.blocks.size());
    for (const Entry& e : p.F[i]) per[static_cast<std::size_t>(e.block)].push_back(&e);
    for (std::size_t k = 0; k < per.size(); ++k) {
      if (per[k].empty()) continue;
      if (p.blocks[k].kind == BlockKind::Dense) {
        d.F[i].push_back(dense_part(static_cast<Index>(k), p.blocks[k].size, per[k]));
      } else {
        Part part;
        part.block = static_cast<Index>(k);
        for (const Entry* e : per[k]) part.idx.push_back(e->row);
        std::sort(part.idx.begin(), part.idx.end());
        part.idx.erase(std::unique(part.idx.begin(), part.idx.end()), part.idx.end());
        part.val = Vec::Zero(static_cast<Index>(part.idx.size()));
        for (const Entry* e : per[k])
          part.val(std::lower_bound(part.idx.begin(), part.idx.end(), e->row) - part.idx.begin()) += e->value;
        d.F[i].push_back(std::move(part));
      }
    }
  }
  return d;
}

BlockMatrix zeros_like(const Data& d) {
  BlockMatrix Z;
  for (const auto& b : d.blocks)
    Z.blocks.push_back(b.kind == BlockKind::Dense ? Mat::Zero(b.size, b.size) : Mat::Zero(b.size, 1));
  return Z;
}

static void add_scaled(const Data& d, std::size_t i, double s, BlockMatrix& out) {
  for (const Part& part : d.F[i]) {
    Mat& O = out.blocks[static_cast<std::size_t>(part.block)];
    const auto q = static_cast<Index>(part.idx.size());
    if (d.blocks[static_cast<std::size_t>(part.block)].kind == BlockKind::Dense) {
      for (Index b = 0; b < q; ++b)
        for (Index a = 0; a < q; ++a) O(part.idx[a], part.idx[b]) += s * part.sub(a, b);
    } else {
      for (Index a = 0; a < q; ++a) O(part.idx[a], 0) += s * part.val(a);
    }
  }
}

BlockMatrix slack_of(const Data& d, const Vec& x) {
  BlockMatrix X = zeros_like(d);
  add_scaled(d, 0, -1.0, X);
  for (Index i = 0; i < x.size(); ++i) add_scaled(d, static_cast<std::size_t>(i + 1), x(i), X);
  return X;
}

double dot(const Data& d, std::size_t i, const BlockMatrix& Y) {
  double s = 0.0;
  for (const Part& part : d.F[i]) {
    const Mat& B = Y.blocks[static_cast<std::size_t>(part.block)];
    const auto q = static_cast<Index>(part.idx.size());
    if (d.blocks[static_cast<std::size_t>(part.block)].kind == BlockKind::Dense) {
      for (Index b = 0; b < q; ++b)
        for (Index a = 0; a < q; ++a) s += part.sub(a, b) * B(part.idx[a], part.idx[b]);
    } else {
      for (Index a = 0; a < q; ++a) s += part.val(a) * B(part.idx[a], 0);
    }
  }
  return s;
}

bool positive_definite(const Data& d, const BlockMatrix& Z, std::vector<Mat>* factors) {
  if (factors) factors->assign(d.blocks.size(), Mat());
  for (std::size_t k = 0; k < d.blocks.size(); ++k) {
    const Mat& B = Z.blocks[k];
    if (!B.allFinite()) return false;
    if (d.blocks[k].kind == BlockKind::Dense) {
      Eigen::LLT<Mat> llt(B);
      if (llt.info() != Eigen::Success) return false;
      if (factors) (*factors)[k] = llt.matrixL();
    } else if (!(B.col(0).minCoeff() > 0.0)) {
      return false;
    }
  }
  return true;
}


bool nt_scaling(const Data& d, const BlockMatrix& X, const BlockMatrix& Y, Scaling& sc) {
  std::vector<Mat> L, R;
  if (!positive_definite(d, X, &L) || !positive_definite(d, Y, &R)) return false;
  sc.lam.assign(d.blocks.size(), Vec());
  sc.Gi.assign(d.blocks.size(), Mat());
  for (std::size_t k = 0; k < d.blocks.size(); ++k) {
    if (d.blocks[k].kind == BlockKind::Dense) {
      const Mat A = R[k].transpose() * L[k];
      Eigen::BDCSVD<Mat> svd(A, Eigen::ComputeFullU | Eigen::ComputeFullV);
      const Vec s = svd.singularValues();
      if (!(s.minCoeff() > 0.0) || !s.allFinite()) return false;
      sc.lam[k] = s;
      sc.Gi[k] = s.cwiseSqrt().cwiseInverse().asDiagonal() * svd.matrixU().transpose() * R[k].transpose();
    } else {
      const Vec x = X.blocks[k].col(0), y = Y.blocks[k].col(0);
      sc.lam[k] = x.cwiseProduct(y).cwiseSqrt();
      sc.Gi[k] = (y.array() / x.array()).sqrt().sqrt().matrix();
    }
  }
  return true;
}

void b_column(const Data& d, const Scaling& sc, std::size_t i, Eigen::Ref<Vec> col) {
  col.setZero();
  for (const Part& part : d.F[i]) {
    const auto k = static_cast<std::size_t>(part.block);
    const Index o = d.offset[k];
    const auto q = static_cast<Index>(part.idx.size());
    if (d.blocks[k].kind == BlockKind::Dense) {
      const Mat& Gi = sc.Gi[k];
      const Index nk = Gi.rows();
      Mat Gs(nk, q);
      for (Index a = 0; a < q; ++a) Gs.col(a) = Gi.col(part.idx[a]);
      Mat T;
      if (part.hub_form) {
        const Mat Z = Gs * part.U;
        Mat Gh(nk, static_cast<Index>(part.hubs.size()));
        for (std::size_t h = 0; h < part.hubs.size(); ++h) Gh.col(static_cast<Index>(h)) = Gs.col(part.hubs[h]);
        T.noalias() = Gh * Z.transpose();
        T += Mat(T.transpose());
      } else {
        const Mat GF = Gs * part.sub;
        T.noalias() = GF * Gs.transpose();
      }
      for (Index c = 0; c < nk; ++c) {
        const Index base = o + c * (c + 1) / 2;
        for (Index r = 0; r < c; ++r) col(base + r) += kSqrt2 * T(r, c);
        col(base + c) += T(c, c);
      }
    } else {
      const auto g = sc.Gi[k].col(0);  // (y / x)^{1/4}: G^{-1} f G^{-T} = f sqrt(y / x)
      for (Index a = 0; a < q; ++a) col(o + part.idx[a]) += part.val(a) * g(part.idx[a]) * g(part.idx[a]);
    }
  }
}

Mat smat(const Vec& v, Index o, Index nk) {
  Mat A(nk, nk);
  for (Index c = 0; c < nk; ++c) {
    const Index base = o + c * (c + 1) / 2;
    for (Index r = 0; r < c; ++r) A(r, c) = A(c, r) = v(base + r) / kSqrt2;
    A(c, c) = v(base + c);
  }
  return A;
}

double max_step(const Data& d, const Scaling& sc, const Vec& dz) {
  double alpha = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < d.blocks.size(); ++k) {
    const Vec& lam = sc.lam[k];
    const Index o = d.offset[k];
    double lo;
    if (d.blocks[k].kind == BlockKind::Dense) {
      const Vec is = lam.cwiseSqrt().cwiseInverse();
      const Mat H = is.asDiagonal() * smat(dz, o, lam.size()) * is.asDiagonal();
      Eigen::SelfAdjointEigenSolver<Mat> es(H, Eigen::EigenvaluesOnly);
      if (es.info() != Eigen::Success) return 0.0;
      lo = es.eigenvalues().minCoeff();
    } else {
      lo = (dz.segment(o, lam.size()).array() / lam.array()).minCoeff();
    }
    if (lo < 0.0) alpha = std::min(alpha, -1.0 / lo);
  }
  return alpha;
}

BlockMatrix unscale_dual(const Data& d, const Scaling& sc, const Vec& v) {
  BlockMatrix dY = zeros_like(d);
  for (std::size_t k = 0; k < d.blocks.size(); ++k) {
    if (d.blocks[k].kind == BlockKind::Dense)
      dY.blocks[k] = sc.Gi[k].transpose() * smat(v, d.offset[k], sc.lam[k].size()) * sc.Gi[k];
    else
      dY.blocks[k].col(0) = v.segment(d.offset[k], sc.lam[k].size()).cwiseProduct(sc.Gi[k].col(0).cwiseAbs2());
  }
  return dY;
}

}  // namespace coevo::sdp::detail::polish
