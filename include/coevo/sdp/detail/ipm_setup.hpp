// Setup of the IPM (detail/ipm.hpp), from the double Problem: the per-block sparse structure of the F_i
// (duplicates merged, zeros dropped), Problem::factors checked, and the Schur kernel chosen per
// (block, constraint) by flop estimate.
#pragma once
#include "coevo/sdp/detail/ipm.hpp"

namespace coevo::sdp::detail {

// ----------------------------------------------------------------------------------------------
// setup

template <class Scalar>
void Ipm<Scalar>::build(const Problem& p) {
  m = p.num_variables();
  spec = p.blocks;
  ntot = p.total_dimension();
  c = p.c.template cast<Scalar>();
  norm_c = c.norm();
  where.assign(spec.size(), -1);
  dense.clear();
  lp.clear();
  for (std::size_t k = 0; k < spec.size(); ++k) {
    if (spec[k].kind == BlockKind::Dense) {
      where[k] = static_cast<int>(dense.size());
      dense.push_back({});
      dense.back().n = spec[k].size;
    } else {
      where[k] = static_cast<int>(lp.size());
      lp.push_back({});
      lp.back().n = spec[k].size;
      lp.back().at.resize(static_cast<std::size_t>(spec[k].size));
      lp.back().f0 = Vec::Zero(spec[k].size);
    }
  }
  // merge duplicates, drop zeros: (matrix, block, row, col) -> value
  std::vector<double> fnorm2(static_cast<std::size_t>(m + 1), 0.0);
  // (a sorted copy of the entries, merged in file order: a std::map per entry cost 0.4 s on the
  // 1.2e6 entries of qap9's reduced problem)
  std::vector<Entry> acc;
  const auto position = [](const Entry& a, const Entry& b) {
    return std::tie(a.block, a.row, a.col) < std::tie(b.block, b.row, b.col);
  };
  for (std::size_t i = 0; i < p.F.size(); ++i) {
    acc.assign(p.F[i].begin(), p.F[i].end());
    std::stable_sort(acc.begin(), acc.end(), position);
    std::size_t merged = 0;
    for (std::size_t e = 0; e < acc.size(); ++e) {
      if (merged > 0 && !position(acc[merged - 1], acc[e])) acc[merged - 1].value += acc[e].value;
      else acc[merged++] = acc[e];
    }
    acc.resize(merged);
    std::map<Index, Term> terms;  // per dense block
    for (const Entry& entry : acc) {
      const double val = entry.value;
      if (val == 0.0) continue;
      const Index blk = entry.block, r = entry.row, s = entry.col;
      fnorm2[i] += (r == s ? 1.0 : 2.0) * val * val;
      const auto kk = static_cast<std::size_t>(blk);
      if (spec[kk].kind == BlockKind::Diagonal) {
        auto& L = lp[static_cast<std::size_t>(where[kk])];
        if (i == 0)
          L.f0(r) = val;
        else
          L.at[static_cast<std::size_t>(r)].push_back({static_cast<int>(i) - 1, val});
      } else {
        auto& t = terms[blk];
        t.con = static_cast<Index>(i);
        t.r.push_back(static_cast<int>(r));
        t.s.push_back(static_cast<int>(s));
        t.v.push_back(val);
        t.vh.push_back(r == s ? 0.5 * val : val);
      }
    }
    for (auto& [blk, t] : terms) {
      std::vector<int> idx(t.r);
      idx.insert(idx.end(), t.s.begin(), t.s.end());
      std::sort(idx.begin(), idx.end());
      idx.erase(std::unique(idx.begin(), idx.end()), idx.end());
      t.idx = idx;
      const auto k = static_cast<Index>(idx.size());
      t.fsub = Mat::Zero(k, k);
      for (std::size_t e = 0; e < t.v.size(); ++e) {
        const auto a = std::lower_bound(idx.begin(), idx.end(), t.r[e]) - idx.begin();
        const auto b = std::lower_bound(idx.begin(), idx.end(), t.s[e]) - idx.begin();
        t.fsub(a, b) = t.v[e];
        t.fsub(b, a) = t.v[e];
      }
      auto& D = dense[static_cast<std::size_t>(where[static_cast<std::size_t>(blk)])];
      if (i == 0)
        D.f0 = std::move(t);
      else
        D.terms.push_back(std::move(t));
    }
  }
  norm_F0 = std::sqrt(static_cast<Scalar>(fnorm2[0]));
  max_norm_F = 0.0;
  for (Index i = 1; i <= m; ++i) max_norm_F = std::max(max_norm_F, std::sqrt(static_cast<Scalar>(fnorm2[static_cast<std::size_t>(i)])));

  attach_factors(p);

  // Kernel choice per (block, j) by flop estimate.
  Eigen::SelfAdjointEigenSolver<Mat> es;
  for (auto& D : dense) {
    // Unfactored terms of a factored block first: a Factored term j pairs only with terms after it,
    // which then all have factors; an unfactored j covers its pairs with the classic kernels.
    std::stable_sort(D.terms.begin(), D.terms.end(), [&D](const Term& a, const Term& b) {
      if (D.factored && a.ft.empty() != b.ft.empty()) return a.ft.empty();
      return a.nnz() > b.nnz();
    });
    double tail = 0.0, tail_k = 0.0, tail_kr = 0.0;
    bool tail_factored = true;  // every term after this one has its eigen-factors
    const double n = static_cast<double>(D.n);
    Index lr_cols = 0;
    for (auto it = D.terms.rbegin(); it != D.terms.rend(); ++it) {
      tail += static_cast<double>(it->nnz());
      const double k = static_cast<double>(it->idx.size());
      const double c1 = 2 * k * k * n + 2 * k * n * n + 2 * tail;
      const double c2 = 2 * k * k * n + 4 * k * tail;
      const double c3 = 10 * static_cast<double>(it->nnz()) * tail;
      double best = std::min({c1, c2, c3});
      it->kernel = (c3 <= c1 && c3 <= c2) ? Kernel::F3 : (c2 <= c1 ? Kernel::F2 : Kernel::F1);
      it->classic = it->kernel;
      // LowRank: F_j = sum_t lam_t u_t u_t' from the eigenvectors of its k x k support; the
      // factorisation (~9 k^3 flops, once) is only worth it when it costs less than a Schur pass.
      // (not in binary128: its software eigenproblems at setup would cost more than the Schur passes
      // of the few iterations an extended-precision run makes)
      const bool factor = ScalarTraits<Scalar>::digits <= 64 && !D.factored && k <= 96 &&
                          9 * k * k * k <= best + 2 * tail;
      if (factor) {
        es.compute(it->fsub);
        const Vec& ev = es.eigenvalues();
        const double big = ev.cwiseAbs().maxCoeff();
        std::vector<Index> keep;
        for (Index t = 0; t < ev.size(); ++t)
          if (std::abs(ev(t)) > 1e-13 * big) keep.push_back(t);
        it->lam.resize(static_cast<Index>(keep.size()));
        it->U.resize(it->fsub.rows(), static_cast<Index>(keep.size()));
        for (std::size_t t = 0; t < keep.size(); ++t) {
          it->lam(static_cast<Index>(t)) = ev(keep[t]);
          it->U.col(static_cast<Index>(t)) = es.eigenvectors().col(keep[t]);
        }
        const double r = static_cast<double>(it->rank());
        tail_k += k;
        tail_kr += k * r;
        // Y u_t and X^{-1} u_t (4 n k r), then per pair (i after j): r_j (2 k_i + 4 k_i r_i)
        const double c4 = 4 * n * k * r + r * (2 * tail_k + 4 * tail_kr);
        if (tail_factored) {  // eligible: every pair (i after j) can use the factors
          it->lowrank_ok = true;
          it->col0 = lr_cols;
          lr_cols += it->rank();
          if (c4 < best) {
            it->kernel = Kernel::LowRank;
            best = c4;
          }
        }
      } else {
        tail_factored = false;
      }
      it->cost = best;
    }
    D.W.resize(D.n, lr_cols);
    D.Z.resize(D.n, lr_cols);
    if (D.factored) {
      // Factored: Y V, V'YV, V'X^{-1}V once (~4 n nnz(V) + 2 r nnz(V)), then ~12 T_i T_j per pair.
      double tail_t = 0.0;
      for (auto it = D.terms.rbegin(); it != D.terms.rend(); ++it) {
        if (it->ft.empty()) break;  // the unfactored terms, all before this one
        const double T = static_cast<double>(it->ft.size());
        tail_t += T;
        if (12.0 * T * tail_t < it->cost) it->kernel = Kernel::Factored;
      }
      D.WV.resize(D.n, D.V.cols());
      D.GY.resize(D.V.cols(), D.V.cols());
      D.GX.resize(D.V.cols(), D.V.cols());
    }
  }

  // workspace
  x = Vec::Zero(m);
  dx = dxa = rd = rhs = Aty = err = Vec::Zero(m);
  for (BlockMatrix* B : {&X, &Y, &Xinv, &Rp, &dX, &dY, &dXa, &dYa, &tmp, &tmp2})
    *B = BlockMatrix::zeros(spec);
  // default-construct in place: copying a fresh Eigen::LLT reads its uninitialised m_info
  lltX.clear();
  lltX.resize(spec.size());
  lltY.clear();
  lltY.resize(spec.size());
  M = Mat::Zero(m, m);
}

// Problem::factors: check that every described block's F_i are reproduced by their terms (else
// invalid_input: a wrong description would silently give a wrong Schur matrix), then keep them.
// An F_i in BlockFactors::unfactored keeps an empty Term::ft: it uses the classic kernels.
template <class Scalar>
void Ipm<Scalar>::attach_factors(const Problem& p) {
  for (std::size_t f = 0; f < p.factors.size(); ++f) {
    const BlockFactors& bf = p.factors[f];
    DenseBlock& D = dense[static_cast<std::size_t>(where[static_cast<std::size_t>(bf.block)])];
    std::vector<int> pos(static_cast<std::size_t>(m + 1), -1);  // matrix index -> D.terms slot
    for (std::size_t a = 0; a < D.terms.size(); ++a) pos[static_cast<std::size_t>(D.terms[a].con)] = static_cast<int>(a);
    SpMat V = bf.V;
    V.makeCompressed();
    std::map<std::pair<int, int>, double> ex;
    const Index nb = p.blocks[static_cast<std::size_t>(bf.block)].size;
    Eigen::MatrixXd acc;  // dense check of a matrix whose expansion has more products than the block has entries
    std::vector<char> skip(static_cast<std::size_t>(m + 1), 0);  // BlockFactors::unfactored: keep their entries
    for (const Index i : bf.unfactored) skip[static_cast<std::size_t>(i)] = 1;
    for (Index i = 1; i <= m; ++i) {
      if (skip[static_cast<std::size_t>(i)]) continue;
      const auto& list = bf.terms[static_cast<std::size_t>(i)];
      ex.clear();
      double products = 0.0;
      for (const FactorTerm& t : list)
        products += static_cast<double>(V.col(static_cast<int>(t.a)).nonZeros()) *
                    static_cast<double>(V.col(static_cast<int>(t.b)).nonZeros());
      // (dense when the expansion is not far below the block's size: a std::map entry per product
      // cost 0.25 s on qap9's reduced problem, 65 x 65 products per term in a block of 65)
      if (16.0 * products > static_cast<double>(nb) * static_cast<double>(nb)) {
        // (the products through the sparse columns: products + nb^2 operations, whatever the terms)
        acc = Eigen::MatrixXd::Zero(nb, nb);
        for (const FactorTerm& t : list)
          for (SpMat::InnerIterator ia(V, static_cast<int>(t.a)); ia; ++ia)
            for (SpMat::InnerIterator ib(V, static_cast<int>(t.b)); ib; ++ib) {
              const double w = 0.5 * t.weight * ia.value() * ib.value();
              acc(ia.row(), ib.row()) += w;
              acc(ib.row(), ia.row()) += w;
            }
        double big = acc.cwiseAbs().maxCoeff();
        const int slot = pos[static_cast<std::size_t>(i)];
        if (slot >= 0) {
          const Term& t = D.terms[static_cast<std::size_t>(slot)];
          for (std::size_t e = 0; e < t.v.size(); ++e) {
            big = std::max(big, std::abs(static_cast<double>(t.v[e])));
            acc(t.r[e], t.s[e]) -= static_cast<double>(t.v[e]);
            if (t.r[e] != t.s[e]) acc(t.s[e], t.r[e]) -= static_cast<double>(t.v[e]);
          }
        }
        Index wr = 0, wc = 0;
        const double worst = acc.cwiseAbs().maxCoeff(&wr, &wc);
        if (worst > 1e-9 * big)
          throw invalid_input("sdp::Solver::setup: factors[" + std::to_string(f) + "] do not reproduce F_" +
                              std::to_string(i) + " on block " + std::to_string(bf.block) + " at (" +
                              std::to_string(std::min(wr, wc)) + ", " + std::to_string(std::max(wr, wc)) +
                              "): difference " + fmt("%.3e", worst));
        if (slot >= 0) D.terms[static_cast<std::size_t>(slot)].ft = list;
        continue;
      }
      for (const FactorTerm& t : list)
        for (SpMat::InnerIterator ia(V, static_cast<int>(t.a)); ia; ++ia)
          for (SpMat::InnerIterator ib(V, static_cast<int>(t.b)); ib; ++ib) {
            const int r = static_cast<int>(std::min(ia.row(), ib.row()));
            const int c2 = static_cast<int>(std::max(ia.row(), ib.row()));
            ex[{r, c2}] += (r == c2 ? t.weight : 0.5 * t.weight) * ia.value() * ib.value();
          }
      const int slot = pos[static_cast<std::size_t>(i)];
      double big = 0.0;
      for (const auto& [rc, d] : ex) big = std::max(big, std::abs(d));
      if (slot >= 0) {
        const Term& t = D.terms[static_cast<std::size_t>(slot)];
        for (std::size_t e = 0; e < t.v.size(); ++e) {
          big = std::max(big, std::abs(static_cast<double>(t.v[e])));
          ex[{t.r[e], t.s[e]}] -= static_cast<double>(t.v[e]);
        }
      }
      for (const auto& [rc, d] : ex)
        if (std::abs(d) > 1e-9 * big)
          throw invalid_input("sdp::Solver::setup: factors[" + std::to_string(f) + "] do not reproduce F_" +
                              std::to_string(i) + " on block " + std::to_string(bf.block) + " at (" +
                              std::to_string(rc.first) + ", " + std::to_string(rc.second) + "): difference " +
                              fmt("%.3e", d));
      if (slot >= 0) D.terms[static_cast<std::size_t>(slot)].ft = list;
    }
    D.factored = true;
    if constexpr (std::is_same_v<Scalar, double>)
      D.V = std::move(V);
    else
      D.V = V.template cast<Scalar>();
  }
}

}  // namespace coevo::sdp::detail
