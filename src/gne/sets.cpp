// Exact projections onto the elementary sets of gne/sets.hpp.
#include "coevo/gne/sets.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "coevo/core/errors.hpp"

namespace coevo::gne {

namespace {

void add_row(LinearRows& r, Index offset, const std::vector<std::pair<Index, double>>& entries,
             double rhs, std::string name) {
  const int row = static_cast<int>(r.h.size());
  for (const auto& [j, v] : entries) r.G.emplace_back(row, static_cast<int>(offset + j), v);
  r.h.push_back(rhs);
  r.names.push_back(std::move(name));
}

void nonneg_rows(Index n, Index offset, LinearRows& rows, const std::string& name) {
  for (Index j = 0; j < n; ++j)
    add_row(rows, offset, {{j, -1.0}}, 0.0, name + ": y[" + std::to_string(j) + "] >= 0");
}

}  // namespace

Box::Box(Vec lo, Vec hi) : lower(std::move(lo)), upper(std::move(hi)) {}

void Box::project(const ConstRef& z, VecRef out) const { detail::project_onto<double>(*this, z, out); }

bool Box::contains(const ConstRef& y, double tol) const {
  return ((y - lower).minCoeff() >= -tol || lower.size() == 0) && (upper - y).minCoeff() >= -tol;
}

void Box::append_rows(Index offset, LinearRows& rows, const std::string& name) const {
  for (Index j = 0; j < dimension(); ++j) {
    if (std::isfinite(lower(j)))
      add_row(rows, offset, {{j, -1.0}}, -lower(j), name + ": y[" + std::to_string(j) + "] >= lower");
    if (std::isfinite(upper(j)))
      add_row(rows, offset, {{j, 1.0}}, upper(j), name + ": y[" + std::to_string(j) + "] <= upper");
  }
}

void Orthant::append_rows(Index offset, LinearRows& rows, const std::string& name) const {
  nonneg_rows(n, offset, rows, name);
}

void Simplex::project(const ConstRef& z, VecRef out) const { detail::project_onto<double>(*this, z, out); }

bool Simplex::contains(const ConstRef& y, double tol) const {
  return y.minCoeff() >= -tol && std::abs(y.sum() - b) <= tol * std::max(1.0, std::abs(b));
}

void Simplex::append_rows(Index offset, LinearRows& rows, const std::string& name) const {
  nonneg_rows(n, offset, rows, name);
  const int row = static_cast<int>(rows.h_eq.size());
  for (Index j = 0; j < n; ++j) rows.G_eq.emplace_back(row, static_cast<int>(offset + j), 1.0);
  rows.h_eq.push_back(b);
  rows.names_eq.push_back(name + ": 1'y = b");
}

void BudgetSet::project(const ConstRef& z, VecRef out) const { detail::project_onto<double>(*this, z, out); }

bool BudgetSet::contains(const ConstRef& y, double tol) const {
  return y.minCoeff() >= -tol && y.sum() - b <= tol * std::max(1.0, std::abs(b));
}

void BudgetSet::append_rows(Index offset, LinearRows& rows, const std::string& name) const {
  nonneg_rows(n, offset, rows, name);
  std::vector<std::pair<Index, double>> ones;
  for (Index j = 0; j < n; ++j) ones.emplace_back(j, 1.0);
  add_row(rows, offset, ones, b, name + ": budget 1'y <= b");
}

void Ball::project(const ConstRef& z, VecRef out) const { detail::project_onto<double>(*this, z, out); }

bool Ball::contains(const ConstRef& y, double tol) const { return (y - center).norm() <= radius + tol; }

void Halfspace::project(const ConstRef& z, VecRef out) const { detail::project_onto<double>(*this, z, out); }

void Halfspace::append_rows(Index offset, LinearRows& rows, const std::string& name) const {
  std::vector<std::pair<Index, double>> e;
  for (Index j = 0; j < a.size(); ++j)
    if (a(j) != 0.0) e.emplace_back(j, a(j));
  add_row(rows, offset, e, b, name + ": a'y <= b");
}

bool ConvexSet::contains(const ConstRef& y, double tol) const {
  if (!box.contains(y, tol)) return false;
  const Vec yy = y;
  for (const auto& g : inequalities)
    if (g.value(yy) > tol) return false;
  return true;
}

Index dimension(const Set& s) {
  return std::visit([](const auto& x) { return x.dimension(); }, s);
}

bool is_polyhedral(const Set& s) {
  return !std::holds_alternative<Ball>(s) && !std::holds_alternative<ConvexSet>(s);
}

void ProductSet::add(Set s, std::string name) {
  const std::string label = name.empty() ? "block " + std::to_string(m_sets.size()) : name;
  auto fail = [&](const std::string& what) { throw invalid_input("ProductSet::add(" + label + "): " + what); };
  std::visit(
      [&](const auto& x) {
        using T = std::decay_t<decltype(x)>;
        if (x.dimension() <= 0) fail("the set must have dimension >= 1");
        if constexpr (std::is_same_v<T, Box>) {
          if (x.upper.size() != x.lower.size()) fail("lower and upper must have the same size");
          for (Index j = 0; j < x.dimension(); ++j)
            if (std::isnan(x.lower(j)) || std::isnan(x.upper(j)) || x.lower(j) > x.upper(j))
              fail("empty or NaN bounds at entry " + std::to_string(j) + ": [" + std::to_string(x.lower(j)) +
                   ", " + std::to_string(x.upper(j)) + "]");
        } else if constexpr (std::is_same_v<T, Simplex>) {
          if (!(x.b > 0) || !std::isfinite(x.b)) fail("simplex needs b > 0, got " + std::to_string(x.b));
        } else if constexpr (std::is_same_v<T, BudgetSet>) {
          if (!(x.b >= 0) || !std::isfinite(x.b)) fail("budget set needs b >= 0, got " + std::to_string(x.b));
        } else if constexpr (std::is_same_v<T, Ball>) {
          if (!(x.radius >= 0) || !x.center.allFinite()) fail("ball needs a finite center and radius >= 0");
        } else if constexpr (std::is_same_v<T, Halfspace>) {
          if (!(x.a.squaredNorm() > 0) || !x.a.allFinite() || !std::isfinite(x.b))
            fail("halfspace needs a finite a != 0 and a finite b");
        } else if constexpr (std::is_same_v<T, ConvexSet>) {
          if (x.box.upper.size() != x.box.lower.size()) fail("box lower/upper sizes differ");
          for (const auto& g : x.inequalities)
            if (!g.value || !g.gradient) fail("inequality '" + g.name + "' needs value and gradient");
        }
      },
      s);
  m_offsets.push_back(m_dim);
  m_dim += gne::dimension(s);
  m_sets.push_back(std::move(s));
  m_names.push_back(label);
}

void ProductSet::project(const ConstRef& z, VecRef out) const {
  for (std::size_t k = 0; k < m_sets.size(); ++k) {
    const Index o = m_offsets[k], n = gne::dimension(m_sets[k]);
    std::visit([&](const auto& s) { detail::project_onto<double>(s, z.segment(o, n), out.segment(o, n)); }, m_sets[k]);
  }
}

template void project<double>(const ProductSet&, const Vec&, Vec&);
template void project<long double>(const ProductSet&, const VecX<long double>&, VecX<long double>&);

bool ProductSet::contains(const ConstRef& y, double tol) const {
  for (std::size_t k = 0; k < m_sets.size(); ++k) {
    const Index o = m_offsets[k], n = gne::dimension(m_sets[k]);
    if (!std::visit([&](const auto& s) { return s.contains(y.segment(o, n), tol); }, m_sets[k])) return false;
  }
  return true;
}

bool ProductSet::is_polyhedral() const {
  return std::all_of(m_sets.begin(), m_sets.end(), [](const Set& s) { return gne::is_polyhedral(s); });
}

void ProductSet::append_rows(LinearRows& rows) const {
  for (std::size_t k = 0; k < m_sets.size(); ++k) {
    std::visit(
        [&](const auto& s) {
          using T = std::decay_t<decltype(s)>;
          if constexpr (std::is_same_v<T, Ball> || std::is_same_v<T, ConvexSet>)
            throw invalid_input("ProductSet::append_rows: block '" + m_names[k] + "' is not polyhedral");
          else
            s.append_rows(m_offsets[k], rows, m_names[k]);
        },
        m_sets[k]);
  }
}

}  // namespace coevo::gne
