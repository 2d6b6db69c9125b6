// The orthogonal NT polish (detail/polish.hpp; docs/sdp.md, "control: the orthogonal NT polish
// (session 14)").
#include "coevo/sdp/detail/polish.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>
#include <vector>

#include "coevo/core/log.hpp"
#include "coevo/core/timer.hpp"
#include "coevo/sdp/certificate.hpp"
#include "coevo/sdp/detail/resolve.hpp"

namespace coevo::sdp::detail {

namespace {

constexpr double kSqrt2 = 1.4142135623730951;

std::string pfmt(const char* f, double a) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, a);
  return buf;
}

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

Index svec_size(const BlockSpec& b) { return b.kind == BlockKind::Dense ? b.size * (b.size + 1) / 2 : b.size; }

Part dense_part(Index block, Index nk, const std::vector<const Entry*>& list) {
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

void add_scaled(const Data& d, std::size_t i, double s, BlockMatrix& out) {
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

// Positive definiteness by Cholesky (dense) or signs (diagonal); the factors when asked.
bool positive_definite(const Data& d, const BlockMatrix& Z, std::vector<Mat>* factors = nullptr) {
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

// The NT scaling of one iterate: per block the scaled point lambda (the diagonal of
// G^{-1} X G^{-T} = G' Y G) and Gi = G^{-1} = S^{-1/2} U' R' (dense; R'L = U S V'), or
// w^{-1/2} = (y / x)^{1/4} per position (diagonal blocks, G = w^{1/2}, w = sqrt(x / y)).
struct Scaling {
  std::vector<Vec> lam;
  std::vector<Mat> Gi;
};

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

// Column i of B' = svec(G^{-1} F_i G^{-T}) (sqrt(2) on off-diagonal entries).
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

// Largest alpha with lambda + alpha smat(dz) positive semidefinite over all blocks (inf if any).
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

}  // namespace

Index orthogonal_polish_rows(const Problem& p) {
  Index D = 0;
  for (const auto& b : p.blocks) D += svec_size(b);
  return D;
}

double orthogonal_polish_iteration_flops(const Problem& p) {
  const auto m = static_cast<double>(p.num_variables());
  const auto D = static_cast<double>(orthogonal_polish_rows(p));
  double f = 2.0 * m * m * D - 2.0 * m * m * m / 3.0 + 8.0 * m * D;  // QR, two solves (Q', Q each)
  for (const auto& b : p.blocks)
    if (b.kind == BlockKind::Dense) f += 40.0 * static_cast<double>(b.size) * static_cast<double>(b.size * b.size);
  // B's build: the dense product per F_i and block at most (the hub form is cheaper)
  for (std::size_t i = 1; i < p.F.size(); ++i) {
    std::vector<double> q(p.blocks.size(), 0.0);
    for (const Entry& e : p.F[i]) q[static_cast<std::size_t>(e.block)] += e.row == e.col ? 1.0 : 2.0;
    for (std::size_t k = 0; k < p.blocks.size(); ++k) {
      const auto nk = static_cast<double>(p.blocks[k].size);
      const double qk = std::min(nk, q[k]);
      if (p.blocks[k].kind == BlockKind::Dense && qk > 0) f += 2.0 * nk * qk * std::min(qk, nk) + 2.0 * nk * nk * qk;
    }
  }
  return f;
}

PolishOutcome orthogonal_polish(const Problem& p, const Vec& x0, const BlockMatrix& Y0, const Settings& st,
                                double double_iteration_work, int first_iteration, double elapsed_s) {
  PolishOutcome out;
  Timer timer;
  const Index m = p.num_variables();
  const double D = static_cast<double>(orthogonal_polish_rows(p));
  const double flops = orthogonal_polish_iteration_flops(p);
  if (m < 1 || x0.size() != m || Y0.blocks.size() != p.blocks.size()) {
    out.why = "no pair to start from";
    return out;
  }
  if (D * static_cast<double>(m) > st.orthogonal_polish_max_entries) {
    out.why = "B' would have " + pfmt("%.3g", D * static_cast<double>(m)) + " entries, above orthogonal_polish_max_entries = " +
              pfmt("%g", st.orthogonal_polish_max_entries);
    return out;
  }
  if (static_cast<double>(m) > D) {
    out.why = "m = " + std::to_string(m) + " exceeds D = " + pfmt("%.0f", D) + ": the constraints are dependent";
    return out;
  }
  if (double_iteration_work > 0.0 && flops > st.orthogonal_polish_cost * double_iteration_work) {
    out.why = "one iteration (" + pfmt("%.3g", flops) + " flops) costs more than orthogonal_polish_cost = " +
              pfmt("%g", st.orthogonal_polish_cost) + " double iterations (" + pfmt("%.3g", double_iteration_work) + " each)";
    return out;
  }
  const Data d = gather(p);
  Vec x = x0;
  BlockMatrix Y = Y0;
  BlockMatrix X = slack_of(d, x);
  Scaling sc;
  if (!nt_scaling(d, X, Y, sc)) {
    out.why = "X = sum x_i F_i - F_0 or Y of the start is not positive definite";
    return out;
  }
  out.started = true;
  auto merit_of = [&](const Vec& xx, const BlockMatrix& XX, const BlockMatrix& YY, Result& r) {
    r.x = xx;
    r.X = XX;
    r.Y = YY;
    return checked_tolerance_merit(p, r, st);
  };
  {
    Result r0;
    out.start_merit = merit_of(x, X, Y, r0);
  }
  if (st.verbose)
    coevo::log_stream(st.log) << "    (orthogonal NT polish: m = " << m << ", B' " << pfmt("%.0f", D) << " x " << m
                              << ", " << pfmt("%.3g", flops) << " flops per iteration; the start's checked merit "
                              << pfmt("%.3g", out.start_merit) << " x the tolerances)\n";
  const auto ntot = static_cast<double>(d.n);
  const auto Dn = static_cast<Index>(D);
  double ref = out.start_merit;
  int last_progress = 0;
  Mat Bt(Dn, m);
  Vec rd(m), rt(Dn);
  out.why = "the iteration cap orthogonal_polish_max_iter = " + std::to_string(st.orthogonal_polish_max_iter) + " was reached";
  for (int it = 1; it <= st.orthogonal_polish_max_iter; ++it) {
    if (!(timer.seconds() + elapsed_s < st.time_limit_s)) {
      out.why = "the time limit was reached";
      break;
    }
    // mu, the dual residual, B' and its QR.
    double xy = 0.0;
    for (std::size_t k = 0; k < d.blocks.size(); ++k) xy += X.blocks[k].cwiseProduct(Y.blocks[k]).sum();
    const double mu = xy / ntot;
    for (Index i = 0; i < m; ++i) rd(i) = p.c(i) - dot(d, static_cast<std::size_t>(i + 1), Y);
    for (Index i = 0; i < m; ++i) b_column(d, sc, static_cast<std::size_t>(i + 1), Bt.col(i));
    Eigen::HouseholderQR<Eigen::Ref<Mat>> qr(Bt);
    const auto R = qr.matrixQR().topLeftCorner(m, m).triangularView<Eigen::Upper>();
    const Vec diagR = qr.matrixQR().diagonal().head(m).cwiseAbs();
    if (!(diagR.minCoeff() > 0.0) || !diagR.allFinite()) {
      out.why = "B' is rank deficient (a zero on R's diagonal)";
      break;
    }
    const Vec y = R.transpose().solve(rd);
    // (dx, v) of v + B' dx = rt, B v = rd (the least-squares form of the NT Newton system)
    auto solve = [&](const Vec& r, Vec& dx, Vec& v) {
      Vec w = qr.householderQ().adjoint() * r;
      dx = R.solve(Vec(w.head(m) - y));
      w.head(m) = y;
      v = qr.householderQ() * w;
    };
    // Predictor: rt = -lambda (sigma = 0).
    rt.setZero();
    for (std::size_t k = 0; k < d.blocks.size(); ++k) {
      const Vec& lam = sc.lam[k];
      for (Index j = 0; j < lam.size(); ++j)
        rt(d.offset[k] + (d.blocks[k].kind == BlockKind::Dense ? j * (j + 1) / 2 + j : j)) = -lam(j);
    }
    Vec dxa, va;
    solve(rt, dxa, va);
    const Vec dXa = rt - va;  // scaled primal direction B' dx
    const double ap_a = std::min(1.0, max_step(d, sc, dXa)), ad_a = std::min(1.0, max_step(d, sc, va));
    double xy_a = 0.0;  // <lambda + ap dXa, lambda + ad dYa> (the scaled pair has <X, Y>)
    for (std::size_t k = 0; k < d.blocks.size(); ++k) {
      const Vec& lam = sc.lam[k];
      const Index o = d.offset[k];
      if (d.blocks[k].kind == BlockKind::Dense) {
        Mat A = ap_a * smat(dXa, o, lam.size()), B = ad_a * smat(va, o, lam.size());
        A.diagonal() += lam;
        B.diagonal() += lam;
        xy_a += A.cwiseProduct(B).sum();
      } else {
        xy_a += ((lam + ap_a * dXa.segment(o, lam.size())).array() * (lam + ad_a * va.segment(o, lam.size())).array()).sum();
      }
    }
    const double sigma = std::clamp(std::pow(std::max(xy_a, 0.0) / std::max(xy, 1e-300), 3.0), 0.0, 1.0);
    // Corrector: lambda o (dX~ + dY~) = sigma mu I - lambda^2 - dXa o dYa (o: the Jordan product).
    for (std::size_t k = 0; k < d.blocks.size(); ++k) {
      const Vec& lam = sc.lam[k];
      const Index o = d.offset[k];
      const Index nk = lam.size();
      if (d.blocks[k].kind == BlockKind::Dense) {
        const Mat A = smat(dXa, o, nk), B = smat(va, o, nk);
        Mat H = -0.5 * (A * B + B * A);
        H.diagonal().array() += sigma * mu - lam.array().square();
        for (Index c = 0; c < nk; ++c) {
          const Index base = o + c * (c + 1) / 2;
          for (Index r = 0; r < c; ++r) rt(base + r) = kSqrt2 * 2.0 * H(r, c) / (lam(r) + lam(c));
          rt(base + c) = H(c, c) / lam(c);
        }
      } else {
        for (Index j = 0; j < nk; ++j)
          rt(o + j) = (sigma * mu - lam(j) * lam(j) - dXa(o + j) * va(o + j)) / lam(j);
      }
    }
    Vec dx, v;
    solve(rt, dx, v);
    const Vec dXs = rt - v;
    double ap = std::min(1.0, st.step_to_boundary * max_step(d, sc, dXs));
    double ad = std::min(1.0, st.step_to_boundary * max_step(d, sc, v));
    // dY = G^{-T} smat(v) G^{-1}
    BlockMatrix dY = zeros_like(d);
    for (std::size_t k = 0; k < d.blocks.size(); ++k) {
      if (d.blocks[k].kind == BlockKind::Dense)
        dY.blocks[k] = sc.Gi[k].transpose() * smat(v, d.offset[k], sc.lam[k].size()) * sc.Gi[k];
      else
        dY.blocks[k].col(0) = v.segment(d.offset[k], sc.lam[k].size()).cwiseProduct(sc.Gi[k].cwiseAbs2());
    }
    // The new pair, each side shortened while its Cholesky fails (rounding at the boundary).
    Vec xn;
    BlockMatrix Xn, Yn;
    bool ok = false, okd = false;
    for (int tries = 0; tries < 20; ++tries) {
      xn = x + ap * dx;
      Xn = slack_of(d, xn);
      if ((ok = positive_definite(d, Xn))) break;
      ap *= 0.8;
    }
    for (int tries = 0; ok && tries < 20; ++tries) {
      Yn = Y;
      for (std::size_t k = 0; k < d.blocks.size(); ++k) Yn.blocks[k] += ad * dY.blocks[k];
      if ((okd = positive_definite(d, Yn))) break;
      ad *= 0.8;
    }
    if (!ok || !okd) {
      out.why = "no step keeps X and Y positive definite";
      break;
    }
    x = std::move(xn);
    X = std::move(Xn);
    Y = std::move(Yn);
    out.iterations = it;
    out.work += flops;
    Result r;
    SolutionCheck chk;
    r.x = x;
    r.X = X;
    r.Y = Y;
    const double merit = checked_tolerance_merit(p, r, st, &chk);
    IterationInfo ii;
    ii.iteration = first_iteration + it;
    ii.primal_objective = chk.primal_objective;
    ii.dual_objective = chk.dual_objective;
    ii.rel_gap = chk.rel_gap;
    ii.primal_infeasibility = chk.slack_residual;
    ii.dual_infeasibility = chk.dual_equation_residual;
    ii.mu = mu;
    ii.step_primal = ap;
    ii.step_dual = ad;
    ii.sigma = sigma;
    ii.time_s = elapsed_s + timer.seconds();
    if (st.verbose) {
      char line[200];
      std::snprintf(line, sizeof line, "%3d %+.7e %+.7e %9.2e %9.2e %9.2e %9.2e %8.2e %8.2e %7.2e  (polish, checked merit %.3g)\n",
                    ii.iteration, ii.primal_objective, ii.dual_objective, ii.rel_gap, ii.primal_infeasibility,
                    ii.dual_infeasibility, mu, ap, ad, sigma, merit);
      coevo::log_stream(st.log) << line;
    }
    if (merit < out.best_merit) {
      out.best_merit = merit;
      out.best = r;
      class_by_check(p, out.best, st);
      out.best.info.iterations = it;
      out.best.info.mu = mu;
    }
    if (st.callback && !st.callback(ii)) {
      out.interrupted = true;
      out.why = "stopped by the callback at iteration " + std::to_string(ii.iteration);
      break;
    }
    if (merit <= 1.0) {
      out.accepted = true;
      out.result = std::move(r);
      out.result.status = Status::Solved;
      out.result.info = out.best.info;
      out.why = "iteration " + std::to_string(it) + ": checked relative gap " + pfmt("%.1e", chk.rel_gap) +
                ", dual equations " + pfmt("%.1e", chk.dual_equation_residual) + ", cone violations " +
                pfmt("%.1e", chk.primal_cone_violation) + " / " + pfmt("%.1e", chk.dual_cone_violation);
      break;
    }
    if (merit < 0.9 * ref) {
      ref = merit;
      last_progress = it;
    } else if (it - last_progress >= 3) {
      out.why = "no progress: the checked merit did not fall by 10 % within 3 iterations (best " +
                pfmt("%.3g", out.best_merit) + " x the tolerances)";
      break;
    }
    if (!nt_scaling(d, X, Y, sc)) {
      out.why = "the NT scaling of iteration " + std::to_string(it) + " failed";
      break;
    }
  }
  return out;
}

}  // namespace coevo::sdp::detail
