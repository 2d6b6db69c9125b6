// The coevo-problem/1 reader and writer (docs/problem-format.md). Field access and the
// "<file>: field '<key>': <problem>" messages come from the instance reader's JsonFields
// (src/dynamics/json_fields.hpp, called, not copied); Matrix Market files from
// dynamics::read_matrix_market / write_matrix_market.
#include "coevo/problem/io.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>

#include "../dynamics/json_fields.hpp"
#include "coevo/core/errors.hpp"
#include "coevo/dynamics/instance_io.hpp"

namespace coevo::problem {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using Fields = dynamics::detail::JsonFields;

struct Context {
  std::optional<fs::path> base;  // folder of the JSON file (none: parsed from memory)
  ReadOptions limits;
};

void refuse_unknown(const Fields& f, const std::set<std::string>& allowed) {
  for (const auto& [key, value] : f.doc().items()) {
    (void)value;
    if (allowed.count(key) == 0) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      f.fail(key, "unknown field (allowed here: " + list + ")");
    }
  }
}

Fields sub_object(const Fields& f, const std::string& key, const json& v, const std::string& label) {
  if (!v.is_object()) f.fail(key, "expected a JSON object, got " + std::string(v.type_name()));
  return Fields(f.path() + ": " + label, v);
}

Index dimension(const Fields& f, const std::string& key, const Context& cx) {
  const Index d = f.positive_int(key);
  if (d > cx.limits.max_dimension)
    f.fail(key, std::to_string(d) + " exceeds the reader limit max_dimension = " + std::to_string(cx.limits.max_dimension));
  return d;
}

void check_dense_size(const Fields& f, const std::string& key, Index rows, Index cols, const Context& cx) {
  if (cols != 0 && rows > cx.limits.max_dense_entries / cols)
    f.fail(key, "a dense " + std::to_string(rows) + " x " + std::to_string(cols) +
                    " matrix exceeds the reader limit max_dense_entries = " + std::to_string(cx.limits.max_dense_entries));
}

// MATRIX: a list of rows, {"rows", "cols", "entries": [[i, j, v], ...]}, or a Matrix Market file.
SpMat matrix(const Fields& f, const std::string& key, Index rows, Index cols, const Context& cx) {
  const json& v = f.get(key);
  const std::string dims = std::to_string(rows) + " x " + std::to_string(cols);
  if (v.is_string()) {
    const std::string name = v.get<std::string>();
    if (!cx.base) f.fail(key, "names the file '" + name + "', but this problem was parsed from memory without a base directory");
    const fs::path file = *cx.base / name;
    SpMat M;
    try {
      M = dynamics::read_matrix_market(file.string());
    } catch (const parse_error& e) {
      f.fail(key, e.what());
    }
    if (M.rows() != rows || M.cols() != cols)
      f.fail(key, file.string() + " is " + std::to_string(M.rows()) + " x " + std::to_string(M.cols()) + ", expected " + dims);
    return M;
  }
  std::vector<Triplet> t;
  if (v.is_array()) {
    if (static_cast<Index>(v.size()) != rows)
      f.fail(key, "has " + std::to_string(v.size()) + " rows, expected " + std::to_string(rows) + " (a " + dims + " matrix)");
    for (Index i = 0; i < rows; ++i) {  // every row's length before any number is read
      const json& row = v[static_cast<std::size_t>(i)];
      if (!row.is_array()) f.fail(key, "row " + std::to_string(i) + " is not a list");
      if (static_cast<Index>(row.size()) != cols)
        f.fail(key, "row " + std::to_string(i) + " has " + std::to_string(row.size()) + " entries, expected " + std::to_string(cols));
    }
    for (Index i = 0; i < rows; ++i)
      for (Index j = 0; j < cols; ++j) {
        const double x = Fields::entry(f, key, v[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)],
                                       "entry (" + std::to_string(i) + ", " + std::to_string(j) + ")");
        if (x != 0.0) t.emplace_back(static_cast<int>(i), static_cast<int>(j), x);
      }
  } else if (v.is_object()) {
    const Fields m(f.path() + ": field '" + key + "'", v);
    refuse_unknown(m, {"rows", "cols", "entries"});
    if (m.nonnegative_int("rows") != rows || m.nonnegative_int("cols") != cols)
      f.fail(key, "is declared " + std::to_string(m.nonnegative_int("rows")) + " x " + std::to_string(m.nonnegative_int("cols")) +
                      ", expected " + dims);
    const json& e = m.get("entries");
    if (!e.is_array()) m.fail("entries", "expected a list of [i, j, value] triplets, got " + std::string(e.type_name()));
    t.reserve(e.size());
    for (std::size_t k = 0; k < e.size(); ++k) {
      const json& x = e[k];
      if (!x.is_array() || x.size() != 3 || !x[0].is_number_integer() || !x[1].is_number_integer())
        m.fail("entries", "entry " + std::to_string(k) + " must be [i, j, value] with integer i, j, got " + x.dump());
      const auto i = x[0].get<long long>(), j = x[1].get<long long>();
      if (i < 0 || j < 0 || i >= rows || j >= cols)
        m.fail("entries", "entry " + std::to_string(k) + " = " + x.dump() + " lies outside the " + dims + " matrix (0-based)");
      t.emplace_back(static_cast<int>(i), static_cast<int>(j), Fields::entry(m, "entries", x[2], "entry " + std::to_string(k) + " value"));
    }
  } else {
    f.fail(key, "expected a matrix (a list of rows, {\"rows\", \"cols\", \"entries\"} or a .mtx file name), got " +
                    std::string(v.type_name()));
  }
  SpMat M(rows, cols);
  M.setFromTriplets(t.begin(), t.end());
  return M;
}

Mat dense_matrix(const Fields& f, const std::string& key, Index rows, Index cols, const Context& cx) {
  check_dense_size(f, key, rows, cols, cx);
  return Mat(matrix(f, key, rows, cols, cx));
}

// VECTOR(n): a list of n numbers, or one number (every entry), when allow_scalar.
Vec vector(const Fields& f, const std::string& key, Index n, bool allow_scalar) {
  const json& v = f.get(key);
  if (allow_scalar && v.is_number()) return Vec::Constant(n, Fields::entry(f, key, v, "the value"));
  return f.vector(key, n);
}

// BOUNDS(n): n entries, each a number or null (no bound: `none`), or one number or null.
Vec bounds(const Fields& f, const std::string& key, Index n, double none) {
  const json& v = f.get(key);
  if (v.is_null()) return Vec::Constant(n, none);
  if (v.is_number()) return Vec::Constant(n, Fields::entry(f, key, v, "the value"));
  if (!v.is_array()) f.fail(key, "expected a list of numbers or nulls, a number or null, got " + std::string(v.type_name()));
  if (static_cast<Index>(v.size()) != n) f.fail(key, "has " + std::to_string(v.size()) + " entries, expected " + std::to_string(n));
  Vec out(n);
  for (Index i = 0; i < n; ++i) {
    const json& e = v[static_cast<std::size_t>(i)];
    out(i) = e.is_null() ? none : Fields::entry(f, key, e, "entry " + std::to_string(i));
  }
  return out;
}

gne::Set local_set(const Fields& f, Index p) {
  const std::string type = f.string("type");
  if (type == "orthant") {
    refuse_unknown(f, {"type"});
    return gne::Orthant{p};
  }
  if (type == "box") {
    refuse_unknown(f, {"type", "lower", "upper"});
    const double inf = std::numeric_limits<double>::infinity();
    return gne::Box(f.has("lower") ? bounds(f, "lower", p, -inf) : Vec::Constant(p, -inf),
                    f.has("upper") ? bounds(f, "upper", p, inf) : Vec::Constant(p, inf));
  }
  if (type == "budget" || type == "simplex") {
    refuse_unknown(f, {"type", "b"});
    const double b = f.number("b");
    if (type == "budget") return gne::BudgetSet{p, b};
    return gne::Simplex{p, b};
  }
  if (type == "ball") {
    refuse_unknown(f, {"type", "center", "radius"});
    return gne::Ball{f.has("center") ? vector(f, "center", p, true) : Vec::Zero(p), f.number("radius")};
  }
  if (type == "halfspace") {
    refuse_unknown(f, {"type", "a", "b"});
    return gne::Halfspace{f.vector("a", p), f.number("b")};
  }
  f.fail("type", "expected one of orthant, box, budget, simplex, ball, halfspace, got '" + type + "'");
}

// "cost": {"f": EXPR, "gradient": [EXPR x p], "mu": number, "L": number} (an ExpressionCost)
ExpressionCost expression_cost(const Fields& f, Index p) {
  refuse_unknown(f, {"f", "gradient", "mu", "L"});
  ExpressionCost c;
  c.f = f.string("f");
  const json& g = f.get("gradient");
  if (!g.is_array()) f.fail("gradient", "expected a list of " + std::to_string(p) + " expressions, got " + std::string(g.type_name()));
  if (static_cast<Index>(g.size()) != p)
    f.fail("gradient", "expected " + std::to_string(p) + " expressions (one per variable), got " + std::to_string(g.size()));
  for (std::size_t k = 0; k < g.size(); ++k) {
    if (!g[k].is_string()) f.fail("gradient", "entry " + std::to_string(k) + ": expected an expression (a string), got " + std::string(g[k].type_name()));
    c.gradient.push_back(g[k].get<std::string>());
  }
  c.mu = f.number("mu");
  c.L = f.number("L");
  return c;
}

Agent agent(const Fields& f, Index n, Index m, const Context& cx) {
  refuse_unknown(f, {"name", "p", "Kbar", "Q", "xbar", "R", "r", "cost", "local", "polyhedron"});
  Agent a;
  if (f.has("name")) a.name = f.string("name");
  const Index p = dimension(f, "p", cx);
  const json& kb = f.get("Kbar");
  if (kb.is_string() && kb.get<std::string>() == "identity") {
    if (p != m) f.fail("Kbar", "\"identity\" needs p = m = " + std::to_string(m) + ", got p = " + std::to_string(p));
    a.Kbar = Mat::Identity(m, m);
  } else {
    a.Kbar = dense_matrix(f, "Kbar", m, p, cx);
  }
  const json& q = f.get("Q");
  if (q.is_number()) {
    a.Q = gne::Weight::scalar(Fields::entry(f, "Q", q, "the weight"));
  } else {
    const Fields qf = sub_object(f, "Q", q, "field 'Q'");
    if (qf.has("diagonal")) {
      refuse_unknown(qf, {"diagonal"});
      a.Q = gne::Weight::diagonal(qf.vector("diagonal", n));
    } else if (qf.has("dense")) {
      refuse_unknown(qf, {"dense"});
      a.Q = gne::Weight::full(dense_matrix(qf, "dense", n, n, cx));
    } else {
      f.fail("Q", "expected a number, {\"diagonal\": [...]} or {\"dense\": MATRIX}");
    }
  }
  a.xbar = vector(f, "xbar", n, true);
  if (f.has("cost")) {
    if (f.has("R") || f.has("r")) f.fail("cost", "an expression cost excludes the fields 'R' and 'r' (f_i is one or the other)");
    a.cost = expression_cost(sub_object(f, "cost", f.get("cost"), "field 'cost'"), p);
  } else {
    QuadraticCost c;
    if (f.has("R")) {
      const json& R = f.get("R");
      if (R.is_number()) c.R = Fields::entry(f, "R", R, "the value") * Mat::Identity(p, p);
      else c.R = dense_matrix(f, "R", p, p, cx);
    }
    if (f.has("r")) c.r = vector(f, "r", p, true);
    a.cost = std::move(c);
  }
  a.local = f.has("local") ? local_set(sub_object(f, "local", f.get("local"), "field 'local'"), p) : gne::Set{gne::Orthant{p}};
  if (f.has("polyhedron")) {
    const Fields pf = sub_object(f, "polyhedron", f.get("polyhedron"), "field 'polyhedron'");
    refuse_unknown(pf, {"G", "h"});
    const json& h = pf.get("h");
    if (!h.is_array()) pf.fail("h", "expected a list of numbers, got " + std::string(h.type_name()));
    const Index k = static_cast<Index>(h.size());
    a.polyhedron = LocalRows{dense_matrix(pf, "G", k, p, cx), pf.vector("h", k)};
  }
  return a;
}

Problem parse_document(const Fields& f, const Context& cx) {
  refuse_unknown(f, {"schema", "name", "n", "m", "A", "B", "x0", "agents", "shared", "next_state_bounds", "H"});
  const std::string schema = f.string("schema");
  if (schema != kSchema) f.fail("schema", "expected \"" + std::string(kSchema) + "\", got \"" + schema + "\"");
  Problem pb;
  if (f.has("name")) pb.name = f.string("name");
  const Index n = dimension(f, "n", cx), m = dimension(f, "m", cx);
  pb.A = matrix(f, "A", n, n, cx);
  pb.B = matrix(f, "B", n, m, cx);
  if (f.has("x0")) pb.x0 = vector(f, "x0", n, true);
  if (f.has("H")) pb.H = dense_matrix(f, "H", m, n, cx);  // pre-stabilizing u = H x + K y
  const json& ag = f.get("agents");
  if (!ag.is_array() || ag.empty()) f.fail("agents", "expected a non-empty list of agents");
  if (static_cast<Index>(ag.size()) > cx.limits.max_dimension) f.fail("agents", "more agents than max_dimension");
  Index p = 0;
  for (std::size_t i = 0; i < ag.size(); ++i) {
    pb.agents.push_back(agent(sub_object(f, "agents", ag[i], "agents[" + std::to_string(i) + "]"), n, m, cx));
    p += pb.agents.back().p();
    if (p > cx.limits.max_dimension) f.fail("agents", "the decision dimension p = sum p_i exceeds max_dimension = " + std::to_string(cx.limits.max_dimension));
  }
  if (f.has("shared")) {
    const json& sh = f.get("shared");
    if (!sh.is_array()) f.fail("shared", "expected a list of {\"C\", \"d\", \"E\", \"names\"} blocks");
    for (std::size_t k = 0; k < sh.size(); ++k) {
      const Fields s = sub_object(f, "shared", sh[k], "shared[" + std::to_string(k) + "]");
      refuse_unknown(s, {"C", "d", "E", "names"});
      const json& d = s.get("d");
      if (!d.is_array()) s.fail("d", "expected a list of numbers, got " + std::string(d.type_name()));
      const Index l = static_cast<Index>(d.size());
      if (l > cx.limits.max_dimension) s.fail("d", "more rows than max_dimension");
      SharedRows rows;
      rows.d = s.vector("d", l);
      rows.C = matrix(s, "C", l, p, cx);
      if (s.has("E")) rows.E = matrix(s, "E", l, n, cx);
      if (s.has("names")) rows.names = s.strings("names", l);
      pb.shared.push_back(std::move(rows));
    }
  }
  if (f.has("next_state_bounds")) {
    const Fields b = sub_object(f, "next_state_bounds", f.get("next_state_bounds"), "field 'next_state_bounds'");
    refuse_unknown(b, {"lower", "upper"});
    const double inf = std::numeric_limits<double>::infinity();
    pb.next_state_bounds = StateBounds{b.has("lower") ? bounds(b, "lower", n, -inf) : Vec::Constant(n, -inf),
                                       b.has("upper") ? bounds(b, "upper", n, inf) : Vec::Constant(n, inf)};
  }
  try {
    pb.check();
  } catch (const parse_error&) {
    throw;
  } catch (const invalid_input& e) {
    throw parse_error(f.path() + ": " + e.what());
  }
  return pb;
}

// ---- writer ----

json rows_of(const Mat& M) {
  json rows = json::array();
  for (Index i = 0; i < M.rows(); ++i) {
    json row = json::array();
    for (Index j = 0; j < M.cols(); ++j) row.push_back(M(i, j));
    rows.push_back(std::move(row));
  }
  return rows;
}

json triplets_of(const SpMat& M) {
  json e = json::array();
  for (int k = 0; k < M.outerSize(); ++k)
    for (SpMat::InnerIterator it(M, k); it; ++it) e.push_back(json::array({it.row(), it.col(), it.value()}));
  return json{{"rows", M.rows()}, {"cols", M.cols()}, {"entries", std::move(e)}};
}

json vec_of(const Vec& v) {
  json a = json::array();
  for (Index i = 0; i < v.size(); ++i) a.push_back(v(i));
  return a;
}

json bounds_of(const Vec& v) {
  json a = json::array();
  for (Index i = 0; i < v.size(); ++i) a.push_back(std::isinf(v(i)) ? json(nullptr) : json(v(i)));
  return a;
}

json set_of(const gne::Set& s) {
  return std::visit(
      [](const auto& set) -> json {
        using T = std::decay_t<decltype(set)>;
        if constexpr (std::is_same_v<T, gne::Orthant>) return {{"type", "orthant"}};
        else if constexpr (std::is_same_v<T, gne::Box>) return {{"type", "box"}, {"lower", bounds_of(set.lower)}, {"upper", bounds_of(set.upper)}};
        else if constexpr (std::is_same_v<T, gne::BudgetSet>) return {{"type", "budget"}, {"b", set.b}};
        else if constexpr (std::is_same_v<T, gne::Simplex>) return {{"type", "simplex"}, {"b", set.b}};
        else if constexpr (std::is_same_v<T, gne::Ball>) return {{"type", "ball"}, {"center", vec_of(set.center)}, {"radius", set.radius}};
        else if constexpr (std::is_same_v<T, gne::Halfspace>) return {{"type", "halfspace"}, {"a", vec_of(set.a)}, {"b", set.b}};
        else throw invalid_input("write_problem: local set: a ConvexSet (functions) cannot be written in coevo-problem/1");
      },
      s);
}

json document(const Problem& pb, const std::optional<std::pair<std::string, std::string>>& mtx) {
  pb.check();
  json j;
  j["schema"] = kSchema;
  if (!pb.name.empty()) j["name"] = pb.name;
  j["n"] = pb.n();
  j["m"] = pb.m();
  j["A"] = mtx ? json(mtx->first) : triplets_of(pb.A);
  j["B"] = mtx ? json(mtx->second) : triplets_of(pb.B);
  if (pb.x0.size() > 0) j["x0"] = vec_of(pb.x0);
  if (pb.H) j["H"] = rows_of(*pb.H);
  json agents = json::array();
  for (const auto& a : pb.agents) {
    json o;
    if (!a.name.empty()) o["name"] = a.name;
    o["p"] = a.p();
    const bool identity = a.Kbar.rows() == a.Kbar.cols() && a.Kbar == Mat::Identity(a.Kbar.rows(), a.Kbar.cols());
    o["Kbar"] = identity ? json("identity") : rows_of(a.Kbar);
    switch (a.Q.kind) {
      case gne::Weight::Kind::Scalar: o["Q"] = a.Q.s; break;
      case gne::Weight::Kind::Diagonal: o["Q"] = json{{"diagonal", vec_of(a.Q.diag)}}; break;
      case gne::Weight::Kind::Dense: o["Q"] = json{{"dense", rows_of(a.Q.dense)}}; break;
    }
    o["xbar"] = vec_of(a.xbar);
    if (const auto* e = std::get_if<ExpressionCost>(&a.cost)) {
      o["cost"] = json{{"f", e->f}, {"gradient", e->gradient}, {"mu", e->mu}, {"L", e->L}};
    } else {
      const auto& c = std::get<QuadraticCost>(a.cost);
      if (c.R.size() > 0) o["R"] = rows_of(c.R);
      if (c.r.size() > 0) o["r"] = vec_of(c.r);
    }
    // the default Orthant{} (n = 0) is the orthant of dimension p_i
    if (const auto* orth = std::get_if<gne::Orthant>(&a.local); orth != nullptr && orth->n == 0) o["local"] = json{{"type", "orthant"}};
    else o["local"] = set_of(a.local);
    if (a.polyhedron) o["polyhedron"] = json{{"G", rows_of(a.polyhedron->G)}, {"h", vec_of(a.polyhedron->h)}};
    agents.push_back(std::move(o));
  }
  j["agents"] = std::move(agents);
  if (!pb.shared.empty()) {
    json sh = json::array();
    for (const auto& s : pb.shared) {
      json o{{"C", triplets_of(s.C)}, {"d", vec_of(s.d)}};
      if (s.E.size() > 0) o["E"] = triplets_of(s.E);
      if (!s.names.empty()) o["names"] = s.names;
      sh.push_back(std::move(o));
    }
    j["shared"] = std::move(sh);
  }
  if (pb.next_state_bounds)
    j["next_state_bounds"] = json{{"lower", bounds_of(pb.next_state_bounds->lower)}, {"upper", bounds_of(pb.next_state_bounds->upper)}};
  return j;
}

}  // namespace

Problem read_problem(const std::string& path, const ReadOptions& options) {
  const Fields f(path);
  Context cx{fs::path(path).parent_path(), options};
  if (cx.base->empty()) cx.base = fs::path(".");
  return parse_document(f, cx);
}

Problem parse_problem(const std::string& json_text, const std::string& source, const std::string& base_dir,
                      const ReadOptions& options) {
  const Fields f(source, Fields::parse(json_text, source));
  Context cx{base_dir.empty() ? std::nullopt : std::optional<fs::path>(base_dir), options};
  return parse_document(f, cx);
}

std::string format_problem(const Problem& problem) { return document(problem, std::nullopt).dump(1) + "\n"; }

void write_problem(const Problem& problem, const std::string& path, const WriteOptions& options) {
  std::optional<std::pair<std::string, std::string>> mtx;
  const fs::path file(path);
  if (options.external_matrices) {
    const std::string stem = file.stem().string();
    mtx = std::make_pair(stem + ".A.mtx", stem + ".B.mtx");
  }
  const json j = document(problem, mtx);
  if (file.has_parent_path()) fs::create_directories(file.parent_path());
  if (mtx) {
    dynamics::write_matrix_market((file.parent_path() / mtx->first).string(), problem.A);
    dynamics::write_matrix_market((file.parent_path() / mtx->second).string(), problem.B);
  }
  std::ofstream out(path);
  if (!out) throw invalid_input("write_problem: cannot write " + path);
  out << j.dump(1) << "\n";
  if (!out) throw invalid_input("write_problem: error while writing " + path);
}

}  // namespace coevo::problem
