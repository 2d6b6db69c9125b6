// Standing Assumption standing:basic (ii): nonempty, Slater feasible set (gne/standing.hpp).
#include "coevo/gne/standing.hpp"

#include <cmath>
#include <limits>
#include <sstream>

#include "coevo/core/validate.hpp"
#include "coevo/gne/feasible_projection.hpp"

namespace coevo::gne {

const char* to_string(FeasibleSetCheck::Verdict v) noexcept {
  switch (v) {
    case FeasibleSetCheck::Verdict::Slater: return "slater";
    case FeasibleSetCheck::Verdict::NoInterior: return "no_interior";
    case FeasibleSetCheck::Verdict::Empty: return "empty";
    case FeasibleSetCheck::Verdict::NotChecked: return "not_checked";
  }
  return "unknown";
}

namespace {

std::string join(const std::vector<std::string>& names) {
  std::string s;
  for (std::size_t k = 0; k < names.size() && k < 8; ++k) s += (k ? "; " : "") + names[k];
  if (names.size() > 8) s += "; ...";
  return s;
}

}  // namespace

FeasibleSetCheck check_feasible_set(const ProductSet& Y, const SharedConstraints& S, const Vec& x, double margin) {
  validate::greater_than(margin, 0.0, "check_feasible_set: margin");
  validate::finite(x, "check_feasible_set: x");
  const Index p = Y.dimension();
  S.validate(p, x.size());
  FeasibleSetCheck out;
  out.margin = margin;
  if (!S.nonlinear.empty() || !Y.is_polyhedral()) {
    out.verdict = FeasibleSetCheck::Verdict::NotChecked;
    out.message = "K(x) is not polyhedral (nonlinear shared constraints or a Ball/ConvexSet block): not checked";
    return out;
  }
  // 1. nonempty: project 0 onto K(x)
  {
    FeasibleSetProjector proj;
    proj.setup(Y, S, x.size());
    proj.set_state(x);
    Vec z = Vec::Zero(p), y(p);
    const Status st = proj.project(z, y);
    if (st == Status::PrimalInfeasible) {
      out.verdict = FeasibleSetCheck::Verdict::Empty;
      out.conflicting = proj.conflicting();
      out.message = "K(x) is empty; inconsistent constraints: " + join(out.conflicting);
      return out;
    }
    if (st != Status::Solved) {
      out.verdict = FeasibleSetCheck::Verdict::NotChecked;
      out.message = "the projection onto K(x) failed (" + std::string(coevo::to_string(st)) + "): " + proj.message();
      return out;
    }
  }
  // 2. Slater: every inequality row (shared and local) tightened by margin ||a_k||, equalities kept.
  LinearRows lr;
  Y.append_rows(lr);
  const Index l = S.rows(), lloc = static_cast<Index>(lr.h.size());
  const Index le = S.rows_eq(), lloc_eq = static_cast<Index>(lr.h_eq.size());
  std::vector<Triplet> t, teq;
  for (int k = 0; k < S.C.outerSize(); ++k)
    for (SpMat::InnerIterator it(S.C, k); it; ++it) t.emplace_back(it.row(), it.col(), it.value());
  for (const auto& e : lr.G) t.emplace_back(static_cast<int>(l) + e.row(), e.col(), e.value());
  for (int k = 0; k < S.C_eq.outerSize(); ++k)
    for (SpMat::InnerIterator it(S.C_eq, k); it; ++it) teq.emplace_back(it.row(), it.col(), it.value());
  for (const auto& e : lr.G_eq) teq.emplace_back(static_cast<int>(le) + e.row(), e.col(), e.value());
  SharedConstraints T;
  T.C.resize(l + lloc, p);
  T.C.setFromTriplets(t.begin(), t.end());
  T.C_eq.resize(le + lloc_eq, p);
  T.C_eq.setFromTriplets(teq.begin(), teq.end());
  Vec rhs, rhs_eq;
  S.rhs(x, rhs);
  S.rhs_eq(x, rhs_eq);
  T.d.resize(l + lloc);
  T.d.head(l) = rhs;
  for (Index k = 0; k < lloc; ++k) T.d(l + k) = lr.h[static_cast<std::size_t>(k)];
  T.d_eq.resize(le + lloc_eq);
  T.d_eq.head(le) = rhs_eq;
  for (Index k = 0; k < lloc_eq; ++k) T.d_eq(le + k) = lr.h_eq[static_cast<std::size_t>(k)];
  Vec row_norm = Vec::Zero(l + lloc);
  {
    const SpMat Ct = T.C.transpose();  // column k = row k of C
    for (int k = 0; k < Ct.outerSize(); ++k) row_norm(k) = Ct.col(k).norm();
  }
  T.d -= margin * row_norm;
  T.names = S.names;
  T.names.resize(static_cast<std::size_t>(l));
  for (Index k = 0; k < l; ++k)
    if (T.names[static_cast<std::size_t>(k)].empty()) T.names[static_cast<std::size_t>(k)] = S.row_name(k);
  T.names.insert(T.names.end(), lr.names.begin(), lr.names.end());
  T.names_eq = S.names_eq;
  T.names_eq.resize(static_cast<std::size_t>(le));
  for (Index k = 0; k < le; ++k)
    if (T.names_eq[static_cast<std::size_t>(k)].empty()) T.names_eq[static_cast<std::size_t>(k)] = S.row_name_eq(k);
  T.names_eq.insert(T.names_eq.end(), lr.names_eq.begin(), lr.names_eq.end());
  ProductSet whole;
  const double inf = std::numeric_limits<double>::infinity();
  whole.add(Box{Vec::Constant(p, -inf), Vec::Constant(p, inf)}, "R^p");
  FeasibleSetProjector proj;
  proj.setup(whole, T, 0);
  proj.set_state(Vec());
  Vec z = Vec::Zero(p), y(p);
  const Status st = proj.project(z, y);
  std::ostringstream os;
  if (st == Status::Solved) {
    out.verdict = FeasibleSetCheck::Verdict::Slater;
    os << "K(x) is nonempty and has a point with slack >= " << margin << " ||a_k|| on every inequality (Slater)";
  } else if (st == Status::PrimalInfeasible) {
    out.verdict = FeasibleSetCheck::Verdict::NoInterior;
    out.conflicting = proj.conflicting();
    os << "K(x) is nonempty but has no point with slack " << margin
       << " ||a_k|| on every inequality (Slater's condition fails); rows that pin it: " << join(out.conflicting);
  } else {
    out.verdict = FeasibleSetCheck::Verdict::NotChecked;
    os << "the Slater test projection failed (" << coevo::to_string(st) << "): " << proj.message();
  }
  out.message = os.str();
  return out;
}

void require_standing_basic(const ProductSet& Y, const SharedConstraints& S, const Vec& x, double margin) {
  const FeasibleSetCheck c = check_feasible_set(Y, S, x, margin);
  if (c.verdict == FeasibleSetCheck::Verdict::Empty || c.verdict == FeasibleSetCheck::Verdict::NoInterior)
    validate::fail("K(x) = Omega(x) ∩ Y", "nonempty with a Slater point (standing:basic (ii))", c.message);
}

}  // namespace coevo::gne
