// Affine matrix expressions (include/coevo/lmi/expression.hpp).
#include "coevo/lmi/expression.hpp"

#include <sstream>

#include "coevo/core/errors.hpp"
#include "coevo/core/validate.hpp"

namespace coevo::lmi {
namespace {

SpMat sparse_identity(Index n) {
  SpMat I(n, n);
  I.setIdentity();
  return I;
}

[[noreturn]] void size_error(const char* op, Index r1, Index c1, Index r2, Index c2) {
  std::ostringstream os;
  os << "lmi::Expr " << op << ": sizes " << r1 << " x " << c1 << " and " << r2 << " x " << c2
     << " do not match";
  throw invalid_input(os.str());
}

SpMat kron_identity_sparse(Index p, const SpMat& M, Index q) {
  // I_p ⊗ M ⊗ I_q
  std::vector<Triplet> t;
  t.reserve(static_cast<std::size_t>(p * q * M.nonZeros()));
  const Index r = M.rows(), c = M.cols();
  for (Index a = 0; a < p; ++a)
    for (int k = 0; k < M.outerSize(); ++k)
      for (SpMat::InnerIterator it(M, k); it; ++it)
        for (Index b = 0; b < q; ++b)
          t.emplace_back(static_cast<int>((a * r + it.row()) * q + b),
                         static_cast<int>((a * c + it.col()) * q + b), it.value());
  SpMat K(p * r * q, p * c * q);
  K.setFromTriplets(t.begin(), t.end());
  return K;
}

}  // namespace

Expr::Expr(Index rows, Index cols) : m_rows(rows), m_cols(cols), m_constant(rows, cols) {
  if (rows < 0 || cols < 0) throw invalid_input("lmi::Expr: negative size");
}

Expr::Expr(const Variable& v) : Expr(v.n, v.n) {
  if (v.id < 0) throw invalid_input("lmi::Expr: the variable handle is empty (id < 0)");
  Term t;
  t.var = v;
  m_terms.push_back(std::move(t));
}

Expr Expr::constant(const SpMat& C) {
  validate::finite(C, "lmi::Expr::constant");  // entry check (docs/reliability.md)
  Expr e(C.rows(), C.cols());
  e.m_constant = C;
  return e;
}

Expr Expr::constant(const Mat& C) { return constant(SpMat(C.sparseView())); }

Expr& Expr::operator+=(const Expr& other) {
  if (other.m_rows != m_rows || other.m_cols != m_cols)
    size_error("+", m_rows, m_cols, other.m_rows, other.m_cols);
  m_constant += other.m_constant;
  m_terms.insert(m_terms.end(), other.m_terms.begin(), other.m_terms.end());
  return *this;
}

Expr& Expr::operator-=(const Expr& other) {
  Expr neg = other;
  neg *= -1.0;
  return *this += neg;
}

Expr& Expr::operator*=(double s) {
  validate::finite(s, "lmi::Expr: scalar factor");  // entry check (docs/reliability.md)
  m_constant *= s;
  for (auto& t : m_terms) t.coef *= s;
  return *this;
}

Expr Expr::left_multiplied(const SpMat& L) const {
  if (L.cols() != m_rows) size_error("L * E", L.rows(), L.cols(), m_rows, m_cols);
  Expr e(L.rows(), m_cols);
  e.m_constant = L * m_constant;
  for (auto t : m_terms) {
    t.L = t.L ? SpMat(L * *t.L) : L;
    e.m_terms.push_back(std::move(t));
  }
  return e;
}

Expr Expr::right_multiplied(const SpMat& R) const {
  if (R.rows() != m_cols) size_error("E * R", m_rows, m_cols, R.rows(), R.cols());
  Expr e(m_rows, R.cols());
  e.m_constant = m_constant * R;
  for (auto t : m_terms) {
    t.R = t.R ? SpMat(*t.R * R) : R;
    e.m_terms.push_back(std::move(t));
  }
  return e;
}

Expr Expr::transposed() const {
  Expr e(m_cols, m_rows);
  e.m_constant = m_constant.transpose();
  for (auto t : m_terms) {
    std::optional<SpMat> L, R;
    if (t.R) L = SpMat(t.R->transpose());
    if (t.L) R = SpMat(t.L->transpose());
    t.L = std::move(L);
    t.R = std::move(R);
    e.m_terms.push_back(std::move(t));
  }
  return e;
}

Expr Expr::kron_identity_left(Index p) const {
  if (p < 1) throw invalid_input("lmi::kron: identity size must be >= 1");
  Expr e(p * m_rows, p * m_cols);
  e.m_constant = kron_identity_sparse(p, m_constant, 1);
  for (auto t : m_terms) {
    if (t.L) t.L = kron_identity_sparse(p, *t.L, 1);
    if (t.R) t.R = kron_identity_sparse(p, *t.R, 1);
    t.p *= p;
    e.m_terms.push_back(std::move(t));
  }
  return e;
}

Expr Expr::kron_identity_right(Index q) const {
  if (q < 1) throw invalid_input("lmi::kron: identity size must be >= 1");
  Expr e(q * m_rows, q * m_cols);
  e.m_constant = kron_identity_sparse(1, m_constant, q);
  for (auto t : m_terms) {
    if (t.L) t.L = kron_identity_sparse(1, *t.L, q);
    if (t.R) t.R = kron_identity_sparse(1, *t.R, q);
    t.q *= q;
    e.m_terms.push_back(std::move(t));
  }
  return e;
}

void Expr::add_term(Term t) {
  if (t.var.id < 0) throw invalid_input("lmi::Expr::add_term: empty variable handle");
  if (t.L && t.L->cols() != t.middle_size())
    size_error("add_term (L)", t.L->rows(), t.L->cols(), t.middle_size(), t.middle_size());
  if (t.R && t.R->rows() != t.middle_size())
    size_error("add_term (R)", t.middle_size(), t.middle_size(), t.R->rows(), t.R->cols());
  if (t.rows() != m_rows || t.cols() != m_cols)
    size_error("add_term", m_rows, m_cols, t.rows(), t.cols());
  m_terms.push_back(std::move(t));
}

Expr operator+(Expr a, const Expr& b) { return a += b; }
Expr operator-(Expr a, const Expr& b) { return a -= b; }
Expr operator-(Expr a) { return a *= -1.0; }
Expr operator*(double s, Expr a) { return a *= s; }
Expr operator*(Expr a, double s) { return a *= s; }
Expr operator*(const SpMat& L, const Expr& e) {
  validate::finite(L, "lmi: left matrix factor");  // entry check (docs/reliability.md)
  return e.left_multiplied(L);
}
Expr operator*(const Expr& e, const SpMat& R) {
  validate::finite(R, "lmi: right matrix factor");  // entry check (docs/reliability.md)
  return e.right_multiplied(R);
}
Expr operator*(const Mat& L, const Expr& e) { return SpMat(L.sparseView()) * e; }
Expr operator*(const Expr& e, const Mat& R) { return e * SpMat(R.sparseView()); }

Expr operator*(const Variable& s, const SpMat& M) {
  if (s.n != 1) throw invalid_input("lmi: scalar * matrix needs a 1 x 1 variable");
  validate::finite(M, "lmi: scalar variable * matrix");  // entry check (docs/reliability.md)
  Expr e(M.rows(), M.cols());
  Term t;
  t.var = s;
  t.q = M.cols();
  t.L = M;
  e.add_term(std::move(t));
  return e;
}
Expr operator*(const Variable& s, const Mat& M) { return s * SpMat(M.sparseView()); }
Expr operator*(const Mat& M, const Variable& s) { return s * M; }

Expr transpose(const Expr& e) { return e.transposed(); }
Expr kron(Index p_identity, const Expr& e) { return e.kron_identity_left(p_identity); }
Expr kron(const Expr& e, Index q_identity) { return e.kron_identity_right(q_identity); }

Expr scaled_identity(const Variable& s, Index n) {
  if (s.n != 1) throw invalid_input("lmi::scaled_identity needs a 1 x 1 variable");
  return Expr(s).kron_identity_right(n);
}

Expr identity(Index n) { return Expr::constant(sparse_identity(n)); }

SymmetricBlocks::SymmetricBlocks(std::vector<Index> sizes) : m_sizes(std::move(sizes)) {
  for (Index s : m_sizes) {
    if (s < 1) throw invalid_input("lmi::SymmetricBlocks: every block size must be >= 1");
    m_offsets.push_back(m_total);
    m_total += s;
  }
}

void SymmetricBlocks::set(Index i, Index j, const Expr& e) {
  const auto nb = static_cast<Index>(m_sizes.size());
  if (i < 0 || j < 0 || i >= nb || j >= nb)
    throw invalid_input("lmi::SymmetricBlocks::set: block index out of range");
  if (i < j) {
    set(j, i, e.transposed());
    return;
  }
  const Index r = m_sizes[static_cast<std::size_t>(i)], c = m_sizes[static_cast<std::size_t>(j)];
  if (e.rows() != r || e.cols() != c) {
    std::ostringstream os;
    os << "lmi::SymmetricBlocks::set(" << i << ", " << j << "): block must be " << r << " x " << c
       << ", got " << e.rows() << " x " << e.cols();
    throw invalid_input(os.str());
  }
  m_blocks.push_back({offset(i), offset(j), i == j, e});
}

SymmetricBlocks SymmetricBlocks::single(const Expr& e) {
  if (e.rows() != e.cols())
    throw invalid_input("lmi: a matrix inequality needs a square expression, got " +
                        std::to_string(e.rows()) + " x " + std::to_string(e.cols()));
  SymmetricBlocks b({e.rows()});
  b.set(0, 0, e);
  return b;
}

}  // namespace coevo::lmi
