// problem::detail::CompiledCost: an ExpressionCost compiled with muparser (PRIVATE dependency).
#include "expression.hpp"

#include <muParser.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <random>
#include <sstream>

#include "coevo/core/errors.hpp"
#include "coevo/core/validate.hpp"

namespace coevo::problem::detail {
namespace {

std::string num(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

// "y[3]" -> "yv_3" (muparser names hold no brackets); indices collected into `used`. Everything
// else is left to muparser, which names unknown symbols itself.
std::string rename(const std::string& expr, std::vector<Index>& used) {
  std::string out;
  const auto word = [&](std::size_t i) { return std::isalnum(static_cast<unsigned char>(expr[i])) || expr[i] == '_'; };
  for (std::size_t i = 0; i < expr.size(); ++i) {
    if (expr[i] == 'y' && (i == 0 || !word(i - 1)) && i + 1 < expr.size() && expr[i + 1] == '[') {
      std::size_t j = i + 2;
      while (j < expr.size() && expr[j] == ' ') ++j;
      const std::size_t d0 = j;
      while (j < expr.size() && std::isdigit(static_cast<unsigned char>(expr[j]))) ++j;
      const std::size_t d1 = j;
      while (j < expr.size() && expr[j] == ' ') ++j;
      if (d1 > d0 && d1 - d0 <= 18 && j < expr.size() && expr[j] == ']') {
        const std::string digits = expr.substr(d0, d1 - d0);
        used.push_back(std::stoll(digits));
        out += "yv_" + digits;
        i = j;
        continue;
      }
    }
    out += expr[i];
  }
  return out;
}

// fourth-order central difference of f along coordinate j at y
double central_difference(const CompiledCost& c, Vec y, Index j) {
  const double h = 1e-3 * std::max(1.0, std::abs(y(j))), y0 = y(j);
  y(j) = y0 + h;
  const double f1 = c.value(y);
  y(j) = y0 - h;
  const double fm1 = c.value(y);
  y(j) = y0 + 2 * h;
  const double f2 = c.value(y);
  y(j) = y0 - 2 * h;
  const double fm2 = c.value(y);
  return (8 * (f1 - fm1) - (f2 - fm2)) / (12 * h);
}

}  // namespace

CompiledCost::CompiledCost(const ExpressionCost& cost, Index p, const std::string& where)
    : m_p(p), m_where(where), m_y(static_cast<std::size_t>(p), 0.0) {
  if (static_cast<Index>(cost.gradient.size()) != p)
    validate::fail(where + ".gradient", std::to_string(p) + " expressions (one per variable, p_i = " + std::to_string(p) + ")",
                   std::to_string(cost.gradient.size()));
  const auto make = [&](const std::string& expr, const std::string& field) {
    auto parser = std::make_unique<mu::Parser>();
    std::vector<Index> used;
    const std::string e = rename(expr, used);
    for (const Index k : used)
      if (k >= p) validate::fail(field, "variables y[0] .. y[" + std::to_string(p - 1) + "]", "y[" + std::to_string(k) + "] in '" + expr + "'");
    try {
      std::sort(used.begin(), used.end());
      used.erase(std::unique(used.begin(), used.end()), used.end());
      for (const Index k : used) parser->DefineVar("yv_" + std::to_string(k), &m_y[static_cast<std::size_t>(k)]);
      parser->SetExpr(e);
      parser->Eval();  // parses now: syntax errors and unknown names surface here
    } catch (const mu::Parser::exception_type& ex) {
      throw invalid_input(field + ": cannot parse expression '" + expr + "': " + ex.GetMsg());
    }
    return parser;
  };
  if (cost.f.empty()) validate::fail(where + ".f", "an expression", "an empty string");
  m_f = make(cost.f, where + ".f");
  for (std::size_t k = 0; k < cost.gradient.size(); ++k)
    m_g.push_back(make(cost.gradient[k], where + ".gradient[" + std::to_string(k) + "]"));
}

CompiledCost::~CompiledCost() = default;
CompiledCost::CompiledCost(CompiledCost&&) noexcept = default;
CompiledCost& CompiledCost::operator=(CompiledCost&&) noexcept = default;

double CompiledCost::value(const gne::ConstRef& y) const {
  for (Index k = 0; k < m_p; ++k) m_y[static_cast<std::size_t>(k)] = y(k);
  try {
    return m_f->Eval();
  } catch (const mu::Parser::exception_type& ex) {
    throw invalid_input(m_where + ".f: evaluation failed: " + ex.GetMsg());
  }
}

void CompiledCost::gradient(const gne::ConstRef& y, gne::VecRef out) const {
  for (Index k = 0; k < m_p; ++k) m_y[static_cast<std::size_t>(k)] = y(k);
  try {
    for (Index k = 0; k < m_p; ++k) out(k) = m_g[static_cast<std::size_t>(k)]->Eval();
  } catch (const mu::Parser::exception_type& ex) {
    throw invalid_input(m_where + ".gradient: evaluation failed: " + ex.GetMsg());
  }
}

gne::Set resolved_set(const gne::Set& s, Index p) {
  if (const auto* o = std::get_if<gne::Orthant>(&s); o != nullptr && o->n == 0) return gne::Orthant{p};
  return s;
}

void check_expression_cost(const ExpressionCost& cost, const gne::Set& local, Index p, const std::string& where) {
  if (!std::isfinite(cost.mu) || cost.mu < 0) validate::fail(where + ".mu", "a finite modulus >= 0", num(cost.mu));
  if (!std::isfinite(cost.L) || cost.L < cost.mu)
    validate::fail(where + ".L", "a finite Lipschitz constant >= mu = " + num(cost.mu), num(cost.L));
  const CompiledCost c(cost, p, where);
  // gradient against central differences of f at three points of Y_i (fixed seed: the check is
  // reproducible); a ConvexSet (Ipopt projection) is sampled at its box centre only
  std::mt19937_64 rng(0x5eed);
  std::normal_distribution<double> gauss;
  const gne::Set Y = resolved_set(local, p);
  Vec z(p), y(p), g(p);
  for (int s = 0; s < 3; ++s) {
    for (Index k = 0; k < p; ++k) z(k) = gauss(rng);
    if (const auto* cs = std::get_if<gne::ConvexSet>(&Y)) {
      y = (0.5 * (cs->box.lower + cs->box.upper)).cwiseMax(cs->box.lower).cwiseMin(cs->box.upper);
      for (Index k = 0; k < p; ++k)
        if (!std::isfinite(y(k))) y(k) = std::isfinite(cs->box.lower(k)) ? cs->box.lower(k) : std::isfinite(cs->box.upper(k)) ? cs->box.upper(k) : 0.0;
    } else {
      std::visit([&](const auto& set) { set.project(z, y); }, Y);
    }
    const double f0 = c.value(y);
    if (!std::isfinite(f0)) validate::fail(where + ".f", "a finite value on Y_i", num(f0) + " at a sampled point");
    c.gradient(y, g);
    for (Index k = 0; k < p; ++k) {
      if (!std::isfinite(g(k)))
        validate::fail(where + ".gradient[" + std::to_string(k) + "]", "a finite value on Y_i", num(g(k)) + " at a sampled point");
      const double fd = central_difference(c, y, k);
      if (std::abs(fd - g(k)) > 1e-5 * (1.0 + std::abs(fd)))
        validate::fail(where + ".gradient[" + std::to_string(k) + "]", "the derivative of f along y[" + std::to_string(k) + "] (central differences: " + num(fd) + ")",
                       num(g(k)) + " at a sampled point of Y_i");
    }
  }
}

}  // namespace coevo::problem::detail
