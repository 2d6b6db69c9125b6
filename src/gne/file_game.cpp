// The gnep-anchor/1 reader (gne/file_game.hpp): nlohmann-json for the file, muparser for the
// expressions. Both are PRIVATE to libcoevo.
#include "coevo/gne/file_game.hpp"

#include <muParser.h>

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <limits>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "coevo/core/errors.hpp"
#include "coevo/gne/quadratic_game.hpp"
#include "../dynamics/json_fields.hpp"

namespace coevo::gne {

using json = nlohmann::json;

namespace {
// "x[12]" -> "xv_12" (muparser names cannot hold brackets); everything else is left to muparser.
std::string rename_variables(const std::string& expr) {
  std::string out;
  for (std::size_t i = 0; i < expr.size(); ++i) {
    const bool word_start = i == 0 || !(std::isalnum(static_cast<unsigned char>(expr[i - 1])) || expr[i - 1] == '_');
    if (expr[i] == 'x' && word_start && i + 1 < expr.size() && expr[i + 1] == '[') {
      std::size_t j = i + 2;
      while (j < expr.size() && expr[j] == ' ') ++j;
      const std::size_t d0 = j;
      while (j < expr.size() && std::isdigit(static_cast<unsigned char>(expr[j]))) ++j;
      const std::size_t d1 = j;
      while (j < expr.size() && expr[j] == ' ') ++j;
      if (d1 > d0 && j < expr.size() && expr[j] == ']') {
        out += "xv_" + expr.substr(d0, d1 - d0);
        i = j;
        continue;
      }
    }
    out += expr[i];
  }
  return out;
}

// The indices k of the names "xv_k" (whole words) in a renamed expression, without repeats.
std::vector<Index> variables_named(const std::string& e) {
  std::vector<Index> out;
  const auto word = [&](std::size_t i) { return std::isalnum(static_cast<unsigned char>(e[i])) || e[i] == '_'; };
  for (std::size_t i = e.find("xv_"); i != std::string::npos; i = e.find("xv_", i + 1)) {
    if (i > 0 && word(i - 1)) continue;
    std::size_t j = i + 3;
    while (j < e.size() && std::isdigit(static_cast<unsigned char>(e[j]))) ++j;
    if (j == i + 3 || j - (i + 3) > 18 || (j < e.size() && word(j))) continue;
    out.push_back(std::stoll(e.substr(i + 3, j - i - 3)));
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}
}  // namespace

struct FileGame::Impl {
  Index n = 0;
  std::vector<Index> offsets, sizes;
  ProductSet Y;
  SharedConstraints S;
  bool has_costs = false;
  std::optional<Mat> M;  // F_affine
  Vec estimation_point;
  // muparser state: the variables point into these buffers
  mutable std::vector<double> xv, defv;
  std::vector<std::pair<std::string, double>> params;
  std::vector<std::string> def_names;
  std::vector<std::unique_ptr<mu::Parser>> defs, F, cost;
  std::string file;

  std::unique_ptr<mu::Parser> make(const std::string& expr, const std::string& where) {
    auto p = std::make_unique<mu::Parser>();
    try {
      const std::string e = rename_variables(expr);
      // only the variables the expression names: defining all n in each of the n expressions of
      // F cost n^2 (a file with 10^5 variables took minutes before any check); an index >= n stays
      // undefined and muparser names it
      for (const Index k : variables_named(e))
        if (k < n) p->DefineVar("xv_" + std::to_string(k), &xv[static_cast<std::size_t>(k)]);
      for (const auto& [name, v] : params) p->DefineConst(name, v);
      for (std::size_t k = 0; k < def_names.size(); ++k) p->DefineVar(def_names[k], &defv[k]);
      p->SetExpr(e);
      p->Eval();  // forces parsing now: unknown names and syntax errors surface here
    } catch (const mu::Parser::exception_type& ex) {
      throw parse_error(file + ": " + where + ": cannot parse expression '" + expr + "': " + ex.GetMsg());
    }
    return p;
  }
  void load(const Vec& y) const {
    for (Index k = 0; k < n; ++k) xv[static_cast<std::size_t>(k)] = y(k);
    for (std::size_t k = 0; k < defs.size(); ++k) defv[k] = defs[k]->Eval();
  }
};

namespace {

[[noreturn]] void perr(const std::string& file, const std::string& what) { throw parse_error(file + ": " + what); }

Vec read_vec(const json& j, const std::string& file, const std::string& key, Index n, double null_value) {
  if (!j.is_array()) perr(file, key + " must be an array");
  if (n >= 0 && static_cast<Index>(j.size()) != n)
    perr(file, key + " must have " + std::to_string(n) + " entries, got " + std::to_string(j.size()));
  Vec v(static_cast<Index>(j.size()));
  for (std::size_t k = 0; k < j.size(); ++k) {
    if (j[k].is_null()) v(static_cast<Index>(k)) = null_value;
    else if (j[k].is_number()) v(static_cast<Index>(k)) = j[k].get<double>();
    else perr(file, key + "[" + std::to_string(k) + "] must be a number or null");
  }
  return v;
}

// An integer of the file (an index or a size): a JSON integer within Index. A float (1e300 would
// be converted with undefined behaviour) or an unsigned value above the Index range is an error.
Index read_index(const json& j, const std::string& file, const std::string& key) {
  if (!j.is_number_integer() || (j.is_number_unsigned() && j.get<std::uint64_t>() > static_cast<std::uint64_t>(
                                                                                   std::numeric_limits<Index>::max())))
    perr(file, key + " must be an integer, got " + (j.is_number() ? j.dump() : std::string(j.type_name())));
  return j.get<Index>();
}

Mat read_mat(const json& j, const std::string& file, const std::string& key, Index cols) {
  if (!j.is_array()) perr(file, key + " must be an array of rows");
  // every row's length is checked before the rows x cols matrix is allocated: a few bytes of
  // "[]" rows must not allocate rows * n doubles
  for (std::size_t r = 0; r < j.size(); ++r)
    if (!j[r].is_array() || static_cast<Index>(j[r].size()) != cols)
      perr(file, key + "[" + std::to_string(r) + "] must be an array of " + std::to_string(cols) + " entries, got " +
                     (j[r].is_array() ? std::to_string(j[r].size()) + " entries" : std::string(j[r].type_name())));
  Mat M(static_cast<Index>(j.size()), cols);
  for (std::size_t r = 0; r < j.size(); ++r)
    M.row(static_cast<Index>(r)) = read_vec(j[r], file, key + "[" + std::to_string(r) + "]", cols, 0.0).transpose();
  return M;
}

double central_diff(const std::function<double(const Vec&)>& f, Vec y, Index j) {
  // fourth-order central difference: exact for polynomials of degree <= 4 up to rounding
  const double h = 1e-3 * std::max(1.0, std::abs(y(j))), y0 = y(j);
  y(j) = y0 + h;
  const double f1 = f(y);
  y(j) = y0 - h;
  const double fm1 = f(y);
  y(j) = y0 + 2 * h;
  const double f2 = f(y);
  y(j) = y0 - 2 * h;
  const double fm2 = f(y);
  return (8 * (f1 - fm1) - (f2 - fm2)) / (12 * h);
}

}  // namespace

std::string to_string(ProblemClass c) {
  switch (c) {
    case ProblemClass::JointlyConvexGnep: return "jointly_convex_gnep";
    case ProblemClass::Nep: return "nep";
    case ProblemClass::GnepPlayerConvex: return "gnep_player_convex";
    case ProblemClass::Vi: return "vi";
  }
  return "unknown";
}

FileGame::FileGame() : m(std::make_unique<Impl>()) {}
FileGame::~FileGame() = default;
FileGame::FileGame(FileGame&&) noexcept = default;
FileGame& FileGame::operator=(FileGame&&) noexcept = default;

Index FileGame::num_agents() const { return static_cast<Index>(m->sizes.size()); }
Index FileGame::block_offset(Index i) const { return m->offsets.at(static_cast<std::size_t>(i)); }
Index FileGame::block_size(Index i) const { return m->sizes.at(static_cast<std::size_t>(i)); }
Index FileGame::dimension() const { return m->n; }
const ProductSet& FileGame::local_set() const { return m->Y; }
const SharedConstraints& FileGame::shared_constraints() const { return m->S; }
bool FileGame::has_costs() const { return m->has_costs; }
bool FileGame::is_affine() const { return m->M.has_value(); }
void FileGame::set_estimation_point(const Vec& y) {
  if (y.size() != m->n) throw invalid_input("FileGame::set_estimation_point: y must have size " + std::to_string(m->n));
  m->estimation_point = y;
}

void FileGame::pseudo_gradient(const Vec& y, const Vec&, Vec& out) const {
  if (y.size() != m->n) throw invalid_input("FileGame::pseudo_gradient: y must have size " + std::to_string(m->n) + ", got " + std::to_string(y.size()));
  m->load(y);
  out.resize(m->n);
  for (Index k = 0; k < m->n; ++k) out(k) = m->F[static_cast<std::size_t>(k)]->Eval();
}

double FileGame::cost(Index i, const Vec& y, const Vec&) const {
  if (!m->has_costs) throw invalid_input("FileGame::cost: this problem (class vi) has no costs");
  if (y.size() != m->n) throw invalid_input("FileGame::cost: y must have size " + std::to_string(m->n));
  m->load(y);
  return m->cost.at(static_cast<std::size_t>(i))->Eval();
}

Mat FileGame::agent_hessian(Index i) const {
  if (!quadratic_costs()) throw invalid_input("FileGame::agent_hessian: the costs are not quadratic (no F_affine)");
  const Index o = block_offset(i), s = block_size(i);
  const Mat H = m->M->block(o, o, s, s);
  return 0.5 * (H + H.transpose());
}

MonotonicityConstants FileGame::constants() const {
  if (m->M) return constants_of_jacobian(*m->M);
  Vec y0 = m->estimation_point;
  if (y0.size() != m->n) {
    y0.resize(m->n);
    m->Y.project(Vec::Ones(m->n), y0);
  }
  Mat J(m->n, m->n);
  Vec Fp, Fm;
  for (Index j = 0; j < m->n; ++j) {
    const double h = 1e-6 * std::max(1.0, std::abs(y0(j)));
    Vec yp = y0, ym = y0;
    yp(j) += h, ym(j) -= h;
    pseudo_gradient(yp, Vec(), Fp);
    pseudo_gradient(ym, Vec(), Fm);
    J.col(j) = (Fp - Fm) / (2 * h);
  }
  MonotonicityConstants c = constants_of_jacobian(J);
  c.exact = false;
  return c;
}

FileProblem read_gnep_file(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw parse_error(file + ": expected a file, found a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw parse_error(file + ": cannot open the file");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw parse_error(file + ": cannot read the file");
  return parse_gnep(text.str(), file);
}

FileProblem parse_gnep(const std::string& text, const std::string& file) {
  // (syntax errors, out-of-range numbers and duplicate keys: coevo::parse_error)
  json j = dynamics::detail::JsonFields::parse(text, file);
  const std::filesystem::path path(file);
  FileProblem prob;
  prob.path = file;
  auto need = [&](const char* key) -> const json& {
    if (!j.contains(key)) perr(file, std::string("missing key '") + key + "'");
    return j.at(key);
  };
  try {
    if (need("schema").get<std::string>() != "gnep-anchor/1")
      perr(file, "schema must be 'gnep-anchor/1', got '" + j.at("schema").get<std::string>() + "'");
    prob.id = j.value("id", path.stem().string());
    prob.title = j.value("title", prob.id);
    const std::string cls = need("class").get<std::string>();
    if (cls == "jointly_convex_gnep") prob.problem_class = ProblemClass::JointlyConvexGnep;
    else if (cls == "nep") prob.problem_class = ProblemClass::Nep;
    else if (cls == "gnep_player_convex") prob.problem_class = ProblemClass::GnepPlayerConvex;
    else if (cls == "vi") prob.problem_class = ProblemClass::Vi;
    else perr(file, "unknown class '" + cls + "'");

    prob.game = std::make_unique<FileGame>();
    FileGame::Impl& g = *prob.game->m;
    g.file = file;
    const json& nj = need("n");
    g.n = read_index(nj, file, "n");
    if (g.n < 1) perr(file, "n must be an integer >= 1, got " + std::to_string(g.n));
    // n is bounded by the data present: F holds one expression per variable, checked before
    // anything of size n is allocated (n = 1e9 with a short F used to allocate 8 GB first)
    const auto& Fj = need("F");
    if (!Fj.is_array() || static_cast<Index>(Fj.size()) != g.n)
      perr(file, "F must be an array of n = " + std::to_string(g.n) + " expressions, got " +
                     (Fj.is_array() ? std::to_string(Fj.size()) + " entries" : std::string(Fj.type_name())));
    g.xv.assign(static_cast<std::size_t>(g.n), 0.0);
    // players: contiguous blocks covering 0..n-1 in order
    Index next = 0;
    for (const auto& pl : need("players")) {
      const json& vj = pl.at("vars");
      if (!vj.is_array()) perr(file, "players[].vars must be an array of variable indices");
      std::vector<Index> vars;
      for (const auto& v : vj) vars.push_back(read_index(v, file, "players[].vars[]"));
      if (vars.empty()) perr(file, "a player owns no variables");
      for (std::size_t k = 0; k < vars.size(); ++k)
        if (vars[k] != next + static_cast<Index>(k))
          perr(file, "players[].vars must be contiguous blocks in order; player '" + pl.value("name", std::string()) +
                         "' has variable " + std::to_string(vars[k]) + " where " + std::to_string(next + static_cast<Index>(k)) +
                         " was expected");
      g.offsets.push_back(next);
      g.sizes.push_back(static_cast<Index>(vars.size()));
      prob.player_names.push_back(pl.value("name", std::to_string(g.sizes.size() - 1)));
      next += static_cast<Index>(vars.size());
    }
    if (next != g.n) perr(file, "the players own " + std::to_string(next) + " variables, but n = " + std::to_string(g.n));
    const Index N = static_cast<Index>(g.sizes.size());
    if (j.contains("params"))
      for (const auto& [k, v] : j.at("params").items()) {
        if (!v.is_number()) perr(file, "params." + k + " must be a number");
        g.params.emplace_back(k, v.get<double>());
      }
    if (j.contains("defs")) {
      const auto& d = j.at("defs");
      g.defv.assign(d.size(), 0.0);
      for (std::size_t k = 0; k < d.size(); ++k) {
        const std::string name = d[k].at(0).get<std::string>();
        // a def may use earlier defs only: define names incrementally
        g.def_names.push_back(name);
        std::vector<std::string> all = g.def_names;
        g.def_names.resize(k);  // only earlier defs visible while parsing this one
        auto p = g.make(d[k].at(1).get<std::string>(), "defs[" + std::to_string(k) + "] (" + name + ")");
        g.def_names = all;
        g.defs.push_back(std::move(p));
      }
    }
    for (std::size_t k = 0; k < Fj.size(); ++k) g.F.push_back(g.make(Fj[k].get<std::string>(), "F[" + std::to_string(k) + "]"));
    if (j.contains("cost")) {
      const auto& c = j.at("cost");
      if (static_cast<Index>(c.size()) != N) perr(file, "cost must have one entry per player (" + std::to_string(N) + "), got " + std::to_string(c.size()));
      for (std::size_t k = 0; k < c.size(); ++k) g.cost.push_back(g.make(c[k].get<std::string>(), "cost[" + std::to_string(k) + "]"));
      g.has_costs = true;
    } else if (prob.problem_class != ProblemClass::Vi) {
      perr(file, "missing key 'cost' (required for class " + cls + ")");
    }
    if (j.contains("F_affine")) {
      const auto& fa = j.at("F_affine");
      g.M = read_mat(fa.at("M"), file, "F_affine.M", g.n);
      if (g.M->rows() != g.n) perr(file, "F_affine.M must be n x n");
    }
    // local sets: bounds, plus local_nonlinear
    const double inf = std::numeric_limits<double>::infinity();
    Vec lo = Vec::Constant(g.n, -inf), hi = Vec::Constant(g.n, inf);
    if (j.contains("bounds")) {
      const auto& b = j.at("bounds");
      if (b.contains("lower")) lo = read_vec(b.at("lower"), file, "bounds.lower", g.n, -inf);
      if (b.contains("upper")) hi = read_vec(b.at("upper"), file, "bounds.upper", g.n, inf);
    }
    for (Index k = 0; k < g.n; ++k)
      if (lo(k) > hi(k))
        perr(file, "bounds are empty for x[" + std::to_string(k) + "]: lower " + std::to_string(lo(k)) + " > upper " + std::to_string(hi(k)));
    std::vector<std::vector<ConvexFunction>> lnl(static_cast<std::size_t>(N));
    if (j.contains("local_nonlinear"))
      for (std::size_t k = 0; k < j.at("local_nonlinear").size(); ++k) {
        const auto& e = j.at("local_nonlinear")[k];
        const Index pl = read_index(e.at("player"), file, "local_nonlinear[" + std::to_string(k) + "].player");
        if (pl < 0 || pl >= N) perr(file, "local_nonlinear[" + std::to_string(k) + "].player out of range");
        const std::string expr = e.at("g").get<std::string>();
        auto parser = std::shared_ptr<mu::Parser>(g.make(expr, "local_nonlinear[" + std::to_string(k) + "].g"));
        FileGame::Impl* gp = &g;
        const Index off = g.offsets[static_cast<std::size_t>(pl)];
        // g depends on the player's own variables only; the others are held at 0 when evaluating
        auto value = [gp, parser, off](const Vec& w) {
          Vec y = Vec::Zero(gp->n);
          y.segment(off, w.size()) = w;
          gp->load(y);
          return parser->Eval();
        };
        ConvexFunction cf;
        cf.name = expr;
        cf.value = value;
        cf.gradient = [value](const Vec& w, Vec& gr) {
          gr.resize(w.size());
          for (Index t = 0; t < w.size(); ++t) gr(t) = central_diff(value, w, t);
        };
        cf.hessian = [value](const Vec& w, Mat& H) {
          const Index s = w.size();
          H.resize(s, s);
          for (Index a = 0; a < s; ++a) {
            const double h = 1e-4 * std::max(1.0, std::abs(w(a)));
            Vec wp = w, wm = w;
            wp(a) += h, wm(a) -= h;
            for (Index b = 0; b < s; ++b) H(b, a) = (central_diff(value, wp, b) - central_diff(value, wm, b)) / (2 * h);
          }
          H = 0.5 * (H + H.transpose()).eval();
        };
        lnl[static_cast<std::size_t>(pl)].push_back(std::move(cf));
      }
    for (Index i = 0; i < N; ++i) {
      const Index o = g.offsets[static_cast<std::size_t>(i)], s = g.sizes[static_cast<std::size_t>(i)];
      Box box{lo.segment(o, s), hi.segment(o, s)};
      const std::string name = "player " + prob.player_names[static_cast<std::size_t>(i)];
      if (lnl[static_cast<std::size_t>(i)].empty()) g.Y.add(box, name);
      else g.Y.add(ConvexSet{box, lnl[static_cast<std::size_t>(i)], 1e-12}, name);
    }
    // shared constraints (and local_linear rows, which are equivalent inside the VI)
    std::vector<Triplet> tc, te;
    std::vector<double> d, de;
    auto add_rows = [&](const json& blk, const std::string& key, std::vector<Triplet>& t, std::vector<double>& rhs,
                        std::vector<std::string>& names, const std::string& prefix) {
      const Mat A = read_mat(blk.at("A"), file, key + ".A", g.n);
      const Vec b = read_vec(blk.at("b"), file, key + ".b", A.rows(), 0.0);
      for (Index r = 0; r < A.rows(); ++r) {
        const int row = static_cast<int>(rhs.size());
        std::ostringstream nm;
        nm << prefix << " row " << r << ": [";
        for (Index c = 0; c < g.n; ++c) {
          if (A(r, c) != 0) t.emplace_back(row, static_cast<int>(c), A(r, c));
          nm << (c ? ", " : "") << A(r, c);
        }
        nm << "] x <= " << b(r);
        rhs.push_back(b(r));
        names.push_back(nm.str());
      }
    };
    if (j.contains("shared_linear")) add_rows(j.at("shared_linear"), "shared_linear", tc, d, g.S.names, "shared_linear");
    if (j.contains("local_linear"))
      for (std::size_t k = 0; k < j.at("local_linear").size(); ++k)
        add_rows(j.at("local_linear")[k], "local_linear[" + std::to_string(k) + "]", tc, d, g.S.names,
                 "local_linear (player " +
                     std::to_string(read_index(j.at("local_linear")[k].at("player"), file,
                                               "local_linear[" + std::to_string(k) + "].player")) + ")");
    if (j.contains("shared_linear_eq")) add_rows(j.at("shared_linear_eq"), "shared_linear_eq", te, de, g.S.names_eq, "shared_linear_eq");
    g.S.C = SpMat(static_cast<Index>(d.size()), g.n);
    g.S.C.setFromTriplets(tc.begin(), tc.end());
    g.S.d = Eigen::Map<const Vec>(d.data(), static_cast<Index>(d.size()));
    g.S.C_eq = SpMat(static_cast<Index>(de.size()), g.n);
    g.S.C_eq.setFromTriplets(te.begin(), te.end());
    g.S.d_eq = Eigen::Map<const Vec>(de.data(), static_cast<Index>(de.size()));
    if (j.contains("shared_nonlinear"))
      for (std::size_t k = 0; k < j.at("shared_nonlinear").size(); ++k) {
        const std::string expr = j.at("shared_nonlinear")[k].at("g").get<std::string>();
        auto parser = std::shared_ptr<mu::Parser>(g.make(expr, "shared_nonlinear[" + std::to_string(k) + "].g"));
        FileGame::Impl* gp = &g;
        auto value = [gp, parser](const Vec& y) {
          gp->load(y);
          return parser->Eval();
        };
        SharedNonlinear sn;
        sn.name = expr;
        sn.value = [value](const Vec& y, const Vec&) { return value(y); };
        sn.gradient = [value](const Vec& y, const Vec&, Vec& gr) {
          gr.resize(y.size());
          for (Index t = 0; t < y.size(); ++t) gr(t) = central_diff(value, y, t);
        };
        g.S.nonlinear.push_back(std::move(sn));
      }
    // acceptance data
    if (j.contains("computed") && j.at("computed").contains("x"))
      prob.computed_x = read_vec(j.at("computed").at("x"), file, "computed.x", g.n, 0.0);
    if (j.contains("tolerance")) {
      prob.tol_x_abs = j.at("tolerance").value("x_abs", prob.tol_x_abs);
      prob.tol_residual = j.at("tolerance").value("residual", prob.tol_residual);
    }
    if (j.contains("reference_solutions"))
      for (const auto& r : j.at("reference_solutions")) {
        ReferencePoint rp;
        rp.label = r.value("label", std::string());
        if (r.contains("x") && r.at("x").is_array()) rp.x = read_vec(r.at("x"), file, "reference_solutions[].x", g.n, 0.0);
        if (r.contains("variational")) {
          const auto& v = r.at("variational");
          rp.variational = v.is_boolean() ? (v.get<bool>() ? "true" : "false") : v.get<std::string>();
        }
        prob.references.push_back(std::move(rp));
      }
  } catch (const json::exception& e) {
    throw parse_error(file + ": unexpected content: " + e.what());
  }
  return prob;
}

}  // namespace coevo::gne
