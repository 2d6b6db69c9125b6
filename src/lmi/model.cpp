// LMI model, compilation to SDPA form, evaluation and verification (include/coevo/lmi/model.hpp).
#include "coevo/lmi/model.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <sstream>
#include <unistd.h>

#include <Eigen/Eigenvalues>

#include "coevo/core/errors.hpp"
#include "coevo/core/timer.hpp"
#include "coevo/sdp/sdpa_io.hpp"

namespace coevo::lmi {
namespace {

bool is_negative(Sense s) { return s == Sense::NegativeSemidefinite || s == Sense::NegativeDefinite; }
bool is_strict(Sense s) { return s == Sense::NegativeDefinite || s == Sense::PositiveDefinite; }

/// (global scalar, row, col) -> value, row <= col within one constraint's block.
struct Coef {
  Index scalar;  // -1 = constant
  Index row;
  Index col;
  double value;
};

SpMat dense_kron(Index p, const Mat& V, Index q) {
  std::vector<Triplet> t;
  const Index n = V.rows();
  t.reserve(static_cast<std::size_t>(p * q * n * n));
  for (Index a = 0; a < p; ++a)
    for (Index j = 0; j < n; ++j)
      for (Index i = 0; i < n; ++i)
        if (V(i, j) != 0.0)
          for (Index b = 0; b < q; ++b)
            t.emplace_back(static_cast<int>((a * n + i) * q + b), static_cast<int>((a * n + j) * q + b),
                           V(i, j));
  SpMat K(p * n * q, p * n * q);
  K.setFromTriplets(t.begin(), t.end());
  return K;
}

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

LinearForm trace(const Variable& v) {
  // Needs the model's offsets: encoded as (variable id, local scalar) and resolved by Model.
  // We store global indices, so trace() is resolved lazily through a marker: see Model::resolve.
  LinearForm f;
  f.constant = 0.0;
  const Index n = v.n;
  switch (v.structure) {
    case Structure::Full:
      for (Index j = 0; j < n; ++j) f.terms.emplace_back(j * (j + 1) / 2 + j, 1.0);
      break;
    case Structure::Diagonal:
      for (Index j = 0; j < n; ++j) f.terms.emplace_back(j, 1.0);
      break;
    case Structure::ScaledIdentity:
      f.terms.emplace_back(0, static_cast<double>(n));
      break;
  }
  // Local indices are tagged with the variable id in the high bits (resolved by the Model).
  for (auto& [k, c] : f.terms) k += static_cast<Index>(v.id + 1) << 40;
  return f;
}

LinearForm value(const Variable& s) {
  if (s.n != 1) throw invalid_input("lmi::value: needs a 1 x 1 variable, got n = " + std::to_string(s.n));
  LinearForm f;
  f.terms.emplace_back(static_cast<Index>(s.id + 1) << 40, 1.0);
  return f;
}

namespace {
/// Local-tagged indices (id + 1) << 40 | k  ->  global scalar indices.
LinearForm resolve(const LinearForm& f, const std::vector<Index>& offsets) {
  LinearForm g;
  g.constant = f.constant;
  for (const auto& [k, c] : f.terms) {
    const Index tag = k >> 40;
    if (tag == 0) {
      g.terms.emplace_back(k, c);
    } else {
      const auto id = static_cast<std::size_t>(tag - 1);
      if (id >= offsets.size()) throw invalid_input("lmi: linear form refers to an unknown variable");
      g.terms.emplace_back(offsets[id] + (k & ((Index{1} << 40) - 1)), c);
    }
  }
  return g;
}
}  // namespace

Variable Model::add_variable(Index n, Structure s, std::string name) {
  if (n < 1) throw invalid_input("lmi::Model: variable '" + name + "' must have size >= 1, got " + std::to_string(n));
  Variable v{static_cast<int>(m_vars.size()), n, s};
  m_vars.push_back(v);
  m_names.push_back(std::move(name));
  m_offsets.push_back(m_num_scalars);
  m_num_scalars += v.scalar_count();
  return v;
}

Variable Model::symmetric(Index n, std::string name) { return add_variable(n, Structure::Full, std::move(name)); }
Variable Model::diagonal(Index n, std::string name) { return add_variable(n, Structure::Diagonal, std::move(name)); }
Variable Model::scaled_identity(Index n, std::string name) {
  return add_variable(n, Structure::ScaledIdentity, std::move(name));
}
Variable Model::scalar(std::string name) { return add_variable(1, Structure::ScaledIdentity, std::move(name)); }

void Model::check_variable(const Variable& v, const char* where) const {
  if (v.id < 0 || static_cast<std::size_t>(v.id) >= m_vars.size() ||
      m_vars[static_cast<std::size_t>(v.id)].n != v.n ||
      m_vars[static_cast<std::size_t>(v.id)].structure != v.structure)
    throw invalid_input(std::string("lmi::Model::") + where + ": a variable does not belong to this model");
}

Index Model::add_lmi(const SymmetricBlocks& blocks, Sense sense, std::string name) {
  for (const auto& pl : blocks.placements())
    for (const auto& t : pl.expr.terms()) check_variable(t.var, "add_lmi");
  m_lmis.push_back({blocks, sense, std::move(name)});
  return num_constraints() - 1;
}

Index Model::add_lmi(const Expr& e, Sense sense, std::string name) {
  return add_lmi(SymmetricBlocks::single(e), sense, std::move(name));
}

Index Model::add_nonnegative(const LinearForm& form, bool strict, std::string name) {
  const LinearForm f = resolve(form, m_offsets);
  // A 1 x 1 LMI: constant + sum c_k x_k, built from 1 x 1 pseudo-variables is not possible for
  // entries of matrix variables, so store it as a placement-free constraint through a helper
  // scalar expression: we encode it as an LMI whose single block is assembled at compile time.
  Expr e(1, 1);
  if (f.constant != 0.0) {
    SpMat c(1, 1);
    c.insert(0, 0) = f.constant;
    e += Expr::constant(c);
  }
  for (const auto& [k, c] : f.terms) {
    // find the variable owning global scalar k
    const auto it = std::upper_bound(m_offsets.begin(), m_offsets.end(), k);
    const auto id = static_cast<std::size_t>(std::distance(m_offsets.begin(), it) - 1);
    const Variable& v = m_vars[id];
    const Index local = k - m_offsets[id];
    // select entry `local` of v: e_i' V e_j (Full: X_ij with i <= j; X_ij + X_ji counted once)
    Index i = 0, j = 0;
    if (v.structure == Structure::Full) {
      j = static_cast<Index>((std::sqrt(8.0 * static_cast<double>(local) + 1.0) - 1.0) / 2.0);
      while (j * (j + 1) / 2 > local) --j;
      while ((j + 1) * (j + 2) / 2 <= local) ++j;
      i = local - j * (j + 1) / 2;
    } else if (v.structure == Structure::Diagonal) {
      i = j = local;
    }
    Term t;
    t.var = v;
    t.coef = c;
    SpMat L(1, v.n), R(v.n, 1);
    L.insert(0, i) = 1.0;
    R.insert(j, 0) = 1.0;
    t.L = L;
    t.R = R;
    e.add_term(std::move(t));
  }
  return add_lmi(e, strict ? Sense::PositiveDefinite : Sense::PositiveSemidefinite, std::move(name));
}

void Model::add_equality(const LinearForm& form, double rhs) {
  if (!std::isfinite(rhs)) throw invalid_input("lmi::Model::add_equality: rhs must be finite");
  m_equalities.push_back({resolve(form, m_offsets), rhs});
}

void Model::maximize_margin(std::optional<double> cap) {
  m_minimize = false;
  m_margin_cap = cap;
}

void Model::minimize(const LinearForm& form, double fixed_margin) {
  m_minimize = true;
  m_cost = resolve(form, m_offsets);
  m_fixed_margin = fixed_margin;
}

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

Mat Model::evaluate(const Expr& e, const Values& values) const {
  Mat M = Mat(e.constant_part());
  for (const auto& t : e.terms()) {
    check_variable(t.var, "evaluate");
    const Mat& V = values[t.var];
    if (V.rows() != t.var.n || V.cols() != t.var.n)
      throw invalid_input("lmi::Model::evaluate: value of '" + name(t.var) + "' has the wrong size");
    SpMat K = dense_kron(t.p, V, t.q);
    SpMat prod = K;
    if (t.L) prod = SpMat(*t.L * prod);
    if (t.R) prod = SpMat(prod * *t.R);
    M += t.coef * Mat(prod);
  }
  return M;
}

Mat Model::evaluate(Index index, const Values& values) const {
  if (index < 0 || index >= num_constraints()) throw invalid_input("lmi::Model::evaluate: no such constraint");
  const auto& l = m_lmis[static_cast<std::size_t>(index)];
  const Index n = l.blocks.size();
  Mat M = Mat::Zero(n, n);
  for (const auto& pl : l.blocks.placements()) {
    const Mat B = evaluate(pl.expr, values);
    if (pl.diagonal) {
      M.block(pl.row0, pl.row0, B.rows(), B.cols()) += 0.5 * (B + B.transpose());
    } else {
      M.block(pl.row0, pl.col0, B.rows(), B.cols()) += B;
      M.block(pl.col0, pl.row0, B.cols(), B.rows()) += B.transpose();
    }
  }
  return M;
}

Verification Model::verify(const Values& values, double rel_tol) const {
  Verification v;
  v.verified = true;
  v.margin = std::numeric_limits<double>::infinity();
  double worst = std::numeric_limits<double>::infinity();
  for (Index i = 0; i < num_constraints(); ++i) {
    const auto& l = m_lmis[static_cast<std::size_t>(i)];
    const Mat M = evaluate(i, values);
    ConstraintCheck c;
    c.name = l.name;
    c.sense = l.sense;
    c.size = M.rows();
    c.scale = std::max(1.0, M.cwiseAbs().maxCoeff());
    if (!M.allFinite()) {
      c.extreme_eigenvalue = std::numeric_limits<double>::quiet_NaN();
      c.holds = false;
    } else {
      Eigen::SelfAdjointEigenSolver<Mat> es(M, Eigen::EigenvaluesOnly);
      const double ext = is_negative(l.sense) ? es.eigenvalues().maxCoeff() : es.eigenvalues().minCoeff();
      c.extreme_eigenvalue = ext;
      const double mg = is_negative(l.sense) ? -ext : ext;  // >= 0 when it holds
      const double tol = rel_tol * c.scale;
      c.holds = is_strict(l.sense) ? mg > tol : mg >= -tol;
      if (is_strict(l.sense)) v.margin = std::min(v.margin, mg);
      else v.max_violation = std::max(v.max_violation, std::max(0.0, -mg));
      if (mg / c.scale < worst) {
        worst = mg / c.scale;
        std::ostringstream os;
        os << "worst constraint '" << l.name << "': " << (is_negative(l.sense) ? "lambda_max = " : "lambda_min = ")
           << ext << (c.holds ? " (holds)" : " (fails)");
        v.message = os.str();
      }
    }
    v.verified = v.verified && c.holds;
    v.constraints.push_back(std::move(c));
  }
  if (!std::isfinite(v.margin)) v.margin = 0.0;
  if (v.message.empty()) v.message = "no constraint";
  return v;
}

SdpBackend csdp_backend(std::string executable) {
  return [exe = std::move(executable)](const sdp::Problem& p) -> SdpOutcome {
    static std::atomic<int> counter{0};
    const auto dir = std::filesystem::temp_directory_path();
    const std::string stem = "coevo_lmi_" + std::to_string(::getpid()) + "_" + std::to_string(counter++);
    const auto in = dir / (stem + ".dat-s");
    const auto sol = dir / (stem + ".sol");
    sdp::write_sdpa(p, in);
    Timer timer;
    const std::string cmd = exe + " '" + in.string() + "' '" + sol.string() + "' > /dev/null 2>&1";
    const int rc = std::system(cmd.c_str());
    SdpOutcome o;
    o.time_s = timer.seconds();
    const int code = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
    std::ifstream f(sol);
    std::filesystem::remove(in);
    if (code == 127 || code < 0) {
      std::filesystem::remove(sol);
      throw backend_unavailable("lmi::csdp_backend: cannot run '" + exe + "' (exit code " + std::to_string(code) + ")");
    }
    o.x = Vec::Zero(p.num_variables());
    bool ok = static_cast<bool>(f);
    for (Index i = 0; ok && i < p.num_variables(); ++i) ok = static_cast<bool>(f >> o.x(i));
    f.close();
    std::filesystem::remove(sol);
    switch (code) {
      case 0: o.status = Status::Solved; break;
      case 3: o.status = Status::AlmostSolved; break;
      case 1: o.status = Status::DualInfeasible; break;
      case 2: o.status = Status::PrimalInfeasible; break;
      case 4: o.status = Status::MaxIterations; break;
      case 5: case 6: o.status = Status::Stalled; break;
      default: o.status = Status::NumericalError; break;
    }
    if (!ok && is_usable(o.status)) o.status = Status::NumericalError;
    o.message = "csdp exit code " + std::to_string(code);
    return o;
  };
}

Solution solve(const Model& model, const SdpBackend& backend, double rel_tol) {
  if (!backend) throw invalid_input("lmi::solve: backend is empty");
  Timer timer;
  const Compiled c = model.compile();
  Solution s;
  s.sdp_variables = c.problem.num_variables();
  s.sdp_dimension = c.problem.total_dimension();
  s.sdp = backend(c.problem);
  if (s.sdp.x.size() != c.problem.num_variables()) s.sdp.x = Vec::Zero(c.problem.num_variables());
  s.values = c.values(s.sdp.x);
  s.solver_margin = c.margin(s.sdp.x);
  s.verification = model.verify(s.values, rel_tol);
  s.time_s = timer.seconds();
  return s;
}

}  // namespace coevo::lmi
