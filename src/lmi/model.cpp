// LMI model: variables, constraints and linear forms, evaluation and verification of a
// solution, and solve() (include/coevo/lmi/model.hpp). The compilation to SDPA form is in
// compile.cpp, the SDP backends in backend.cpp.
#include "coevo/lmi/model.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <Eigen/Eigenvalues>

#include "coevo/core/errors.hpp"
#include "coevo/core/timer.hpp"
#include "internal.hpp"

namespace coevo::lmi {

using detail::is_negative;
using detail::is_strict;

namespace {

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

LinearForm detail::resolve(const LinearForm& f, const std::vector<Index>& offsets) {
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
  const LinearForm f = detail::resolve(form, m_offsets);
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
  m_equalities.push_back({detail::resolve(form, m_offsets), rhs});
}

void Model::maximize_margin(std::optional<double> cap) {
  m_minimize = false;
  m_margin_cap = cap;
}

void Model::minimize(const LinearForm& form, double fixed_margin) {
  m_minimize = true;
  m_cost = detail::resolve(form, m_offsets);
  m_fixed_margin = fixed_margin;
}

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
