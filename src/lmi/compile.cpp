// The compilation of an LMI model to SDPA form (Model::compile, Compiled::values;
// include/coevo/lmi/model.hpp).
#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

#include "coevo/core/errors.hpp"
#include "coevo/lmi/model.hpp"
#include "internal.hpp"

namespace coevo::lmi {

using detail::is_negative;
using detail::is_strict;
using detail::resolve;

namespace {

/// (global scalar, row, col) -> value, row <= col within one constraint's block.
struct Coef {
  Index scalar;  // -1 = constant
  Index row;
  Index col;
  double value;
};

/// Middle-matrix entries (u, w, value) of I_p ⊗ B_k ⊗ I_q for scalar k of a variable.
template <typename F>
void for_each_basis_entry(const Term& t, Index k, F&& f) {
  const Index n = t.var.n;
  auto idx = [&](Index a, Index i, Index b) { return (a * n + i) * t.q + b; };
  switch (t.var.structure) {
    case Structure::Full: {
      // k = j (j + 1) / 2 + i, i <= j
      Index j = static_cast<Index>((std::sqrt(8.0 * static_cast<double>(k) + 1.0) - 1.0) / 2.0);
      while (j * (j + 1) / 2 > k) --j;
      while ((j + 1) * (j + 2) / 2 <= k) ++j;
      const Index i = k - j * (j + 1) / 2;
      for (Index a = 0; a < t.p; ++a)
        for (Index b = 0; b < t.q; ++b) {
          f(idx(a, i, b), idx(a, j, b));
          if (i != j) f(idx(a, j, b), idx(a, i, b));
        }
      break;
    }
    case Structure::Diagonal:
      for (Index a = 0; a < t.p; ++a)
        for (Index b = 0; b < t.q; ++b) f(idx(a, k, b), idx(a, k, b));
      break;
    case Structure::ScaledIdentity:
      for (Index u = 0; u < t.middle_size(); ++u) f(u, u);
      break;
  }
}

void place(std::vector<Coef>& out, Index scalar, const SymmetricBlocks::Placement& pl, Index r,
           Index c, double v) {
  if (v == 0.0) return;
  if (pl.diagonal) {
    const Index a = std::min(r, c), b = std::max(r, c);
    out.push_back({scalar, pl.row0 + a, pl.row0 + b, r == c ? v : 0.5 * v});
  } else {
    out.push_back({scalar, pl.col0 + c, pl.row0 + r, v});  // row0 + r > col0 + c
  }
}

/// The same coefficients as outer products: scalar's coefficient gets value (v_g v_h' + v_h v_g') / 2
/// with v_g, v_h sparse vectors of the constraint block, numbered in a pool (sdp::BlockFactors).
struct FCoef {
  Index scalar;
  int g, h;
  double value;
};

struct VectorPool {
  using SparseVector = std::vector<std::pair<Index, double>>;
  std::map<SparseVector, int> id;
  std::vector<SparseVector> vecs;
  int get(SparseVector v) {
    auto [it, fresh] = id.try_emplace(v, static_cast<int>(vecs.size()));
    if (fresh) vecs.push_back(std::move(v));
    return it->second;
  }
};

void expand(const SymmetricBlocks& blocks, const std::vector<Index>& offsets,
            std::vector<Coef>& out, VectorPool* pool = nullptr, std::vector<FCoef>* fout = nullptr) {
  for (const auto& pl : blocks.placements()) {
    const Expr& e = pl.expr;
    const SpMat& C0 = e.constant_part();
    for (int k = 0; k < C0.outerSize(); ++k)
      for (SpMat::InnerIterator it(C0, k); it; ++it) place(out, -1, pl, it.row(), it.col(), it.value());
    for (const auto& t : e.terms()) {
      const Index m = t.middle_size();
      SpMat L, Rt;
      if (t.L) L = *t.L; else { L.resize(m, m); L.setIdentity(); }
      if (t.R) Rt = SpMat(t.R->transpose()); else { Rt.resize(m, m); Rt.setIdentity(); }
      L.makeCompressed();
      Rt.makeCompressed();
      const Index base = offsets[static_cast<std::size_t>(t.var.id)];
      for (Index k = 0; k < t.var.scalar_count(); ++k) {
        for_each_basis_entry(t, k, [&](Index u, Index w) {
          for (SpMat::InnerIterator li(L, static_cast<int>(u)); li; ++li)
            for (SpMat::InnerIterator ri(Rt, static_cast<int>(w)); ri; ++ri)
              place(out, base + k, pl, li.row(), ri.row(), t.coef * li.value() * ri.value());
          if (fout == nullptr) return;
          // coef L(:,u) R(w,:): used as sym on a diagonal placement, as C + C' off it
          VectorPool::SparseVector g, h;
          for (SpMat::InnerIterator li(L, static_cast<int>(u)); li; ++li)
            if (li.value() != 0.0) g.emplace_back(pl.row0 + li.row(), li.value());
          for (SpMat::InnerIterator ri(Rt, static_cast<int>(w)); ri; ++ri)
            if (ri.value() != 0.0) h.emplace_back((pl.diagonal ? pl.row0 : pl.col0) + ri.row(), ri.value());
          if (g.empty() || h.empty() || t.coef == 0.0) return;
          const int a = pool->get(std::move(g)), b = pool->get(std::move(h));
          fout->push_back({base + k, std::min(a, b), std::max(a, b), pl.diagonal ? t.coef : 2.0 * t.coef});
        });
      }
    }
  }
}

void sum_duplicates(std::vector<Coef>& v) {
  std::sort(v.begin(), v.end(), [](const Coef& a, const Coef& b) {
    return std::tie(a.scalar, a.row, a.col) < std::tie(b.scalar, b.row, b.col);
  });
  std::size_t w = 0;
  for (std::size_t r = 0; r < v.size(); ++r) {
    if (w > 0 && v[w - 1].scalar == v[r].scalar && v[w - 1].row == v[r].row &&
        v[w - 1].col == v[r].col)
      v[w - 1].value += v[r].value;
    else
      v[w++] = v[r];
  }
  v.resize(w);
}

}  // namespace

Compiled Model::compile() const {
  Compiled out;
  out.variables = m_vars;
  out.scalar_offset = m_offsets;

  // 1. eliminate equalities: subst[k] over global scalars (map form while eliminating)
  std::vector<std::map<Index, double>> sub(static_cast<std::size_t>(m_num_scalars));
  std::vector<double> sub_const(static_cast<std::size_t>(m_num_scalars), 0.0);
  std::vector<bool> alive(static_cast<std::size_t>(m_num_scalars), true);
  for (Index k = 0; k < m_num_scalars; ++k) sub[static_cast<std::size_t>(k)][k] = 1.0;
  for (const auto& eq : m_equalities) {
    std::map<Index, double> row;
    double cst = eq.form.constant;
    for (const auto& [k, c] : eq.form.terms) {
      const auto uk = static_cast<std::size_t>(k);
      cst += c * sub_const[uk];
      for (const auto& [j, a] : sub[uk]) row[j] += c * a;
    }
    Index pivot = -1;
    double best = 0.0;
    for (const auto& [j, a] : row)
      if (std::abs(a) > best) { best = std::abs(a); pivot = j; }
    if (pivot < 0 || best < 1e-14) {
      if (std::abs(cst - eq.rhs) > 1e-12 * std::max(1.0, std::abs(eq.rhs)))
        throw invalid_input("lmi::Model: an equality constraint is inconsistent with the others");
      continue;
    }
    // x_p = (rhs - cst - sum_{j != p} a_j x_j) / a_p
    const double ap = row[pivot];
    std::map<Index, double> expr_p;
    for (const auto& [j, a] : row)
      if (j != pivot) expr_p[j] = -a / ap;
    const double const_p = (eq.rhs - cst) / ap;
    for (Index k = 0; k < m_num_scalars; ++k) {
      auto& s = sub[static_cast<std::size_t>(k)];
      const auto it = s.find(pivot);
      if (it == s.end()) continue;
      const double w = it->second;
      s.erase(it);
      sub_const[static_cast<std::size_t>(k)] += w * const_p;
      for (const auto& [j, a] : expr_p) s[j] += w * a;
    }
    alive[static_cast<std::size_t>(pivot)] = false;
  }
  std::vector<Index> sdp_index(static_cast<std::size_t>(m_num_scalars), -1);
  Index m = 0;
  for (Index k = 0; k < m_num_scalars; ++k)
    if (alive[static_cast<std::size_t>(k)]) sdp_index[static_cast<std::size_t>(k)] = m++;
  out.substitution.resize(static_cast<std::size_t>(m_num_scalars));
  for (Index k = 0; k < m_num_scalars; ++k) {
    auto& f = out.substitution[static_cast<std::size_t>(k)];
    f.constant = sub_const[static_cast<std::size_t>(k)];
    for (const auto& [j, a] : sub[static_cast<std::size_t>(k)])
      if (a != 0.0) f.terms.emplace_back(sdp_index[static_cast<std::size_t>(j)], a);
  }

  bool any_strict = false;
  for (const auto& l : m_lmis) any_strict = any_strict || is_strict(l.sense);
  const bool use_margin = any_strict && !m_minimize;
  sdp::Problem& P = out.problem;
  P.resize_variables(m + (use_margin ? 1 : 0));
  if (use_margin) {
    out.margin_index = m;
    P.c(m) = -1.0;  // max t = min -t
  } else if (m_minimize) {
    for (const auto& [k, w] : m_cost.terms)
      for (const auto& [j, a] : out.substitution[static_cast<std::size_t>(k)].terms) P.c(j) += w * a;
  }

  // 2. every constraint: expand, substitute, emit (diagonal-only ones go to one LP block)
  struct Pending {
    std::vector<Coef> coefs;
    const Lmi* lmi;
    bool diagonal;
    VectorPool pool;
    std::vector<FCoef> fcoefs;
  };
  std::vector<Pending> pend;
  Index lp_size = 0;
  for (const auto& l : m_lmis) {
    Pending p{{}, &l, true, {}, {}};
    expand(l.blocks, m_offsets, p.coefs, &p.pool, &p.fcoefs);
    sum_duplicates(p.coefs);
    for (const auto& c : p.coefs)
      if (c.row != c.col && c.value != 0.0) { p.diagonal = false; break; }
    if (p.diagonal) lp_size += l.blocks.size();
    pend.push_back(std::move(p));
  }
  if (use_margin && m_margin_cap) lp_size += 1;
  const Index lp_block = lp_size > 0 ? P.add_block(sdp::BlockKind::Diagonal, lp_size) : -1;
  Index lp_off = 0;
  for (const auto& p : pend) {
    const Index size = p.lmi->blocks.size();
    Index block = lp_block, off = 0;
    if (p.diagonal) {
      off = lp_off;
      lp_off += size;
    } else {
      block = P.add_block(sdp::BlockKind::Dense, size);
    }
    const double sgn = is_negative(p.lmi->sense) ? -1.0 : 1.0;  // slack = sgn * E (- t I)
    for (const auto& c : p.coefs) {
      if (c.value == 0.0) continue;
      const Index r = off + c.row, col = off + c.col;
      if (c.scalar < 0) {
        P.add_entry(0, block, r, col, -sgn * c.value);
        continue;
      }
      const auto& f = out.substitution[static_cast<std::size_t>(c.scalar)];
      if (f.constant != 0.0) P.add_entry(0, block, r, col, -sgn * c.value * f.constant);
      for (const auto& [j, a] : f.terms) P.add_entry(j + 1, block, r, col, sgn * c.value * a);
    }
    if (is_strict(p.lmi->sense)) {
      for (Index i = 0; i < size; ++i) {
        if (use_margin)
          P.add_entry(*out.margin_index + 1, block, off + i, off + i, -1.0);
        else if (m_fixed_margin != 0.0)
          P.add_entry(0, block, off + i, off + i, m_fixed_margin);
      }
    }
    if (p.diagonal) continue;
    // The same matrices as symmetrised outer products (sdp::BlockFactors), for the Schur matrix.
    VectorPool pool = p.pool;
    std::vector<std::vector<sdp::FactorTerm>> terms(static_cast<std::size_t>(P.num_variables() + 1));
    for (const auto& fc : p.fcoefs) {
      const auto& f = out.substitution[static_cast<std::size_t>(fc.scalar)];
      for (const auto& [j, a] : f.terms)
        terms[static_cast<std::size_t>(j + 1)].push_back({fc.g, fc.h, sgn * fc.value * a});
    }
    if (is_strict(p.lmi->sense) && use_margin)
      for (Index i = 0; i < size; ++i) {
        const int e = pool.get({{i, 1.0}});
        terms[static_cast<std::size_t>(*out.margin_index + 1)].push_back({e, e, -1.0});
      }
    for (auto& list : terms) {  // merge repeated (a, b)
      std::sort(list.begin(), list.end(), [](const sdp::FactorTerm& x, const sdp::FactorTerm& y) {
        return std::tie(x.a, x.b) < std::tie(y.a, y.b);
      });
      std::size_t w = 0;
      for (std::size_t r = 0; r < list.size(); ++r) {
        if (w > 0 && list[w - 1].a == list[r].a && list[w - 1].b == list[r].b)
          list[w - 1].weight += list[r].weight;
        else
          list[w++] = list[r];
      }
      list.resize(w);
      std::erase_if(list, [](const sdp::FactorTerm& t) { return t.weight == 0.0; });
    }
    sdp::BlockFactors bf;
    bf.block = block;
    bf.terms = std::move(terms);
    std::vector<Triplet> tv;
    for (std::size_t v = 0; v < pool.vecs.size(); ++v)
      for (const auto& [r, x] : pool.vecs[v]) tv.emplace_back(static_cast<int>(r), static_cast<int>(v), x);
    bf.V.resize(size, static_cast<Index>(pool.vecs.size()));
    bf.V.setFromTriplets(tv.begin(), tv.end());
    P.factors.push_back(std::move(bf));
  }
  if (use_margin && m_margin_cap) {  // cap - t >= 0
    P.add_entry(*out.margin_index + 1, lp_block, lp_off, lp_off, -1.0);
    P.add_entry(0, lp_block, lp_off, lp_off, -*m_margin_cap);
  }
  if (P.blocks.empty()) throw invalid_input("lmi::Model::compile: the model has no constraint");
  // repeated positions (from substitutions) are summed: some SDPA readers reject duplicates
  for (auto& Fi : P.F) {
    std::sort(Fi.begin(), Fi.end(), [](const sdp::Entry& a, const sdp::Entry& b) {
      return std::tie(a.block, a.row, a.col) < std::tie(b.block, b.row, b.col);
    });
    std::size_t w = 0;
    for (std::size_t r = 0; r < Fi.size(); ++r) {
      if (w > 0 && Fi[w - 1].block == Fi[r].block && Fi[w - 1].row == Fi[r].row && Fi[w - 1].col == Fi[r].col)
        Fi[w - 1].value += Fi[r].value;
      else
        Fi[w++] = Fi[r];
    }
    Fi.resize(w);
    const double big = std::accumulate(Fi.begin(), Fi.end(), 0.0,
                                       [](double m, const sdp::Entry& e) { return std::max(m, std::abs(e.value)); });
    std::erase_if(Fi, [&](const sdp::Entry& e) { return std::abs(e.value) <= 1e-15 * big; });
  }
  P.validate();
  return out;
}

Values Compiled::values(const Vec& x) const {
  if (x.size() != problem.num_variables())
    throw invalid_input("lmi::Compiled::values: x must have size " + std::to_string(problem.num_variables()) +
                        ", got " + std::to_string(x.size()));
  Values v;
  for (const auto& var : variables) {
    Mat M = Mat::Zero(var.n, var.n);
    const Index base = scalar_offset[static_cast<std::size_t>(var.id)];
    auto val = [&](Index k) {
      const auto& f = substitution[static_cast<std::size_t>(base + k)];
      double s = f.constant;
      for (const auto& [j, a] : f.terms) s += a * x(j);
      return s;
    };
    switch (var.structure) {
      case Structure::Full:
        for (Index j = 0; j < var.n; ++j)
          for (Index i = 0; i <= j; ++i) M(i, j) = M(j, i) = val(j * (j + 1) / 2 + i);
        break;
      case Structure::Diagonal:
        for (Index i = 0; i < var.n; ++i) M(i, i) = val(i);
        break;
      case Structure::ScaledIdentity:
        M.diagonal().setConstant(val(0));
        break;
    }
    v.of.push_back(std::move(M));
  }
  return v;
}

double Compiled::margin(const Vec& x) const { return margin_index ? x(*margin_index) : 0.0; }

}  // namespace coevo::lmi
