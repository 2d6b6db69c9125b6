// Instance files: JSON + Matrix Market + edge lists (docs/instance-format.md).
#include "coevo/dynamics/instance_io.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <istream>
#include <iomanip>
#include <limits>
#include <optional>
#include <sstream>

#include "coevo/core/errors.hpp"
#include "coevo/core/text_lines.hpp"
#include "coevo/dynamics/market_generator.hpp"
#include "coevo/dynamics/network.hpp"
#include "json_fields.hpp"

namespace coevo::dynamics {
namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

std::string strip_comment(const std::string& line) {
  const auto pos = line.find_first_of("#%");
  return pos == std::string::npos ? line : line.substr(0, pos);
}

bool blank(const std::string& s) { return s.find_first_not_of(" \t\r\n") == std::string::npos; }

// Where file-valued fields are looked up: the JSON file's folder, or nothing (JSON from memory
// without a base directory: file-valued fields are refused).
using BaseDir = std::optional<fs::path>;

fs::path referenced_file(const detail::JsonFields& f, const std::string& key, const BaseDir& base) {
  const std::string name = f.get(key).get<std::string>();
  if (!base)
    f.fail(key, "names the file '" + name +
                    "', but this instance was parsed from memory without a base directory");
  return *base / name;
}

// A matrix field: inline rows, or the name of a .mtx file relative to the JSON file's folder.
Mat matrix_field(const detail::JsonFields& f, const std::string& key, Index rows, Index cols, const BaseDir& base) {
  const json& v = f.get(key);
  if (!v.is_string()) return f.matrix(key, rows, cols);
  const fs::path file = referenced_file(f, key, base);
  SpMat M;
  try {
    M = read_matrix_market(file.string());
  } catch (const parse_error& e) {
    f.fail(key, e.what());
  }
  if (M.rows() != rows || M.cols() != cols)
    f.fail(key, file.string() + " is " + std::to_string(M.rows()) + " x " + std::to_string(M.cols()) +
                    ", expected " + std::to_string(rows) + " x " + std::to_string(cols));
  return Mat(M);
}

SpMat sparse_field(const detail::JsonFields& f, const std::string& key, Index rows, Index cols, const BaseDir& base) {
  const json& v = f.get(key);
  if (!v.is_string()) return f.matrix(key, rows, cols).sparseView();
  const fs::path file = referenced_file(f, key, base);
  SpMat M;
  try {
    M = read_matrix_market(file.string());
  } catch (const parse_error& e) {
    f.fail(key, e.what());
  }
  if (M.rows() != rows || M.cols() != cols)
    f.fail(key, file.string() + " is " + std::to_string(M.rows()) + " x " + std::to_string(M.cols()) +
                    ", expected " + std::to_string(rows) + " x " + std::to_string(cols));
  return M;
}

std::vector<std::pair<Index, Index>> edges_field(const detail::JsonFields& f, Index n_F, const BaseDir& base) {
  const json& v = f.get("edges");
  if (!v.is_string()) return f.edges("edges", n_F);
  const fs::path file = referenced_file(f, "edges", base);
  std::vector<EdgeListEntry> list;
  try {
    list = read_edge_list(file.string());
  } catch (const parse_error& e) {
    f.fail("edges", e.what());
  }
  std::vector<std::pair<Index, Index>> out;
  for (std::size_t e = 0; e < list.size(); ++e) {
    const auto& [i, j, w] = list[e];
    if (i >= n_F || j >= n_F || i == j)
      f.fail("edges", file.string() + ": edge " + std::to_string(e) + " (" + std::to_string(i) + ", " +
                          std::to_string(j) + ") must join two distinct followers in [0, " +
                          std::to_string(n_F) + ")");
    if (w != 1.0)
      f.fail("edges", file.string() + ": edge " + std::to_string(e) +
                          " has weight != 1 (follower-follower weights are 1, paper sec:case_study)");
    out.emplace_back(std::min(i, j), std::max(i, j));
  }
  return out;
}

// xbar: N x n_F rows, or N numbers (xbar_i = c_i 1), or a .mtx file.
Mat xbar_field(const detail::JsonFields& f, Index N, Index n_F, const BaseDir& base) {
  const json& v = f.get("xbar");
  if (v.is_array() && !v.empty() && v[0].is_number()) {
    const Vec c = f.vector("xbar", N);
    Mat X(N, n_F);
    for (Index i = 0; i < N; ++i) X.row(i).setConstant(c(i));
    return X;
  }
  return matrix_field(f, "xbar", N, n_F, base);
}

// xmax: one number (constant bound), n_F numbers, or a .mtx file (n_F x 1).
Vec xmax_field(const detail::JsonFields& f, Index n_F, const BaseDir& base) {
  const json& v = f.get("xmax");
  if (v.is_number()) return Vec::Constant(n_F, f.number("xmax"));
  if (v.is_string()) return matrix_field(f, "xmax", n_F, 1, base).col(0);
  return f.vector("xmax", n_F);
}

std::string fmt(double x) {
  std::ostringstream os;
  os << std::setprecision(17) << x;
  return os.str();
}

json to_list(const Vec& v) {
  json a = json::array();
  for (Index i = 0; i < v.size(); ++i) a.push_back(v(i));
  return a;
}

// The reader proper, over a parsed document; `base` resolves file-valued fields.
MarketInstance instance_from(const detail::JsonFields& f, const BaseDir& base) {
  const std::string& path = f.path();
  MarketInstance inst;
  inst.N = f.positive_int("N");
  inst.m = f.positive_int("m");
  inst.n_F = f.positive_int("nF");
  for (const auto& [key, value] : {std::pair<const char*, Index>{"N", inst.N}, {"m", inst.m}, {"nF", inst.n_F}})
    if (value > max_dimension)
      f.fail(key, std::to_string(value) + " is above the limit max_dimension = " + std::to_string(max_dimension));
  // xbar is stored dense (N x n_F): refuse what cannot be stored (docs/fuzzing.md).
  if (inst.N * inst.n_F > max_dense_entries)
    f.fail("nF", "N x nF = " + std::to_string(inst.N) + " x " + std::to_string(inst.n_F) +
                     " dense targets exceed the limit max_dense_entries = " + std::to_string(max_dense_entries));
  inst.alpha = f.number("alpha");
  inst.seed = f.has("seed") ? static_cast<std::uint64_t>(f.nonnegative_int("seed")) : 0;
  inst.edges = edges_field(f, inst.n_F, base);
  if (f.has("E") && f.nonnegative_int("E") != inst.num_edges())
    f.fail("E", "says " + std::to_string(f.nonnegative_int("E")) + " edges but 'edges' lists " +
                    std::to_string(inst.num_edges()));
  if (f.has("infl_type")) inst.influencer_type = f.strings("infl_type", inst.m);
  inst.W_FI = sparse_field(f, "W_FI", inst.n_F, inst.m, base);
  for (int h = 0; h < inst.W_FI.outerSize(); ++h)
    for (SpMat::InnerIterator it(inst.W_FI, h); it; ++it)
      if (!(it.value() >= 0.0))
        f.fail("W_FI", "entry (" + std::to_string(it.row()) + ", " + std::to_string(it.col()) +
                           ") = " + fmt(it.value()) + " must be >= 0");
  inst.W_FI.prune(0.0);
  inst.r = f.vector("r", inst.N);
  inst.q = f.vector("q", inst.N);
  inst.p = f.vector("p", inst.N);
  inst.upsilon = f.vector("upsilon", inst.N);
  inst.varrho = f.vector("varrho", inst.N);
  inst.budget = f.has("budget") ? f.vector("budget", inst.N)
                                : Vec(inst.p.cwiseProduct(inst.upsilon).cwiseProduct(inst.varrho));
  inst.iota = f.vector("iota", inst.m);
  inst.xbar = xbar_field(f, inst.N, inst.n_F, base);
  inst.xmax = xmax_field(f, inst.n_F, base);

  // Dynamics: tau given, or from the rule; A and B given, or built from the network.
  Network net;
  try {
    net = network_of(inst);
  } catch (const invalid_input& e) {
    f.fail("edges", e.what());
  }
  if (f.has("tau")) {
    inst.tau = f.number("tau");
    inst.tau_rule = f.has("tau_rule") ? f.string("tau_rule") : std::string("given");
  } else {
    const std::string rule = f.has("tau_rule") ? f.string("tau_rule") : std::string("full");
    TauRule tr{};
    try {
      tr = tau_rule_from_string(rule);
    } catch (const invalid_input& e) {
      f.fail("tau_rule", e.what());
    }
    const double factor = f.has("tau_factor") ? f.number("tau_factor") : 1.75;
    if (!net.connected()) f.fail("edges", "the network is not connected (prop:stab needs a connected graph)");
    inst.tau = sampling_time(net, factor, tr);
    inst.tau_rule = rule;
  }
  if (!(inst.tau > 0) || !std::isfinite(inst.tau)) f.fail("tau", "must be finite and > 0, got " + fmt(inst.tau));
  inst.A_F = f.has("A") ? sparse_field(f, "A", inst.n_F, inst.n_F, base)
                        : follower_matrix(net, Vec::Constant(inst.n_F, inst.alpha), inst.tau);
  inst.B_F = f.has("B") ? sparse_field(f, "B", inst.n_F, inst.m, base) : influencer_matrix(net, inst.tau);
  try {
    inst.validate();
  } catch (const invalid_input& e) {
    throw parse_error(path + ": " + e.what());
  }
  try {
    (void)require_schur(inst.A_F, "A_F");
  } catch (const invalid_input& e) {
    f.fail(f.has("A") ? "A" : "tau", e.what());
  }
  return inst;
}

}  // namespace

MarketInstance read_instance(const std::string& path_in) {
  std::string path = path_in;
  if (fs::is_directory(path)) path = (fs::path(path) / "instance.json").string();
  const detail::JsonFields f(path);
  return instance_from(f, fs::path(path).parent_path());
}

MarketInstance parse_instance(const std::string& json_text, const std::string& source,
                              const std::string& base_dir) {
  const detail::JsonFields f(source, detail::JsonFields::parse(json_text, source));
  return instance_from(f, base_dir.empty() ? BaseDir{} : BaseDir{fs::path(base_dir)});
}

void write_instance(const MarketInstance& inst, const std::string& dir) {
  inst.validate();
  fs::create_directories(dir);
  const fs::path d(dir);
  json j;
  j["format"] = "coevo-market-instance";
  j["version"] = 1;
  j["N"] = inst.N;
  j["m"] = inst.m;
  j["nF"] = inst.n_F;
  j["E"] = inst.num_edges();
  j["seed"] = inst.seed;
  j["alpha"] = inst.alpha;
  j["tau"] = inst.tau;
  j["tau_rule"] = inst.tau_rule;
  j["edges"] = "edges.txt";
  write_edge_list((d / "edges.txt").string(), inst.edges);
  if (!inst.influencer_type.empty()) j["infl_type"] = inst.influencer_type;
  j["W_FI"] = "W_FI.mtx";
  write_matrix_market((d / "W_FI.mtx").string(), inst.W_FI);
  j["A"] = "A_F.mtx";
  write_matrix_market((d / "A_F.mtx").string(), inst.A_F);
  j["B"] = "B_F.mtx";
  write_matrix_market((d / "B_F.mtx").string(), inst.B_F);
  j["r"] = to_list(inst.r);
  j["q"] = to_list(inst.q);
  j["p"] = to_list(inst.p);
  j["upsilon"] = to_list(inst.upsilon);
  j["varrho"] = to_list(inst.varrho);
  j["budget"] = to_list(inst.budget);
  j["iota"] = to_list(inst.iota);
  bool constant_rows = true;
  for (Index i = 0; i < inst.N; ++i)
    constant_rows = constant_rows && (inst.xbar.row(i).array() == inst.xbar(i, 0)).all();
  if (constant_rows) {
    j["xbar"] = to_list(inst.xbar.col(0));
  } else {
    j["xbar"] = "xbar.mtx";
    write_matrix_market((d / "xbar.mtx").string(), SpMat(inst.xbar.sparseView()));
  }
  if ((inst.xmax.array() == inst.xmax(0)).all()) j["xmax"] = inst.xmax(0);
  else j["xmax"] = to_list(inst.xmax);
  std::ofstream out(d / "instance.json");
  if (!out) throw invalid_input("write_instance: cannot write " + (d / "instance.json").string());
  out << j.dump(1) << "\n";  // nlohmann writes doubles in shortest round-trip form
}

namespace {

// Whole-token numbers: "2.5" is not a node id and "1e" is not a weight.
bool parse_node_id(const std::string& tok, long long& out) {
  if (tok.empty()) return false;
  char* end = nullptr;
  errno = 0;
  out = std::strtoll(tok.c_str(), &end, 10);
  return end != tok.c_str() && *end == '\0' && errno != ERANGE;
}
bool parse_number(const std::string& tok, double& out) {
  if (tok.empty()) return false;
  char* end = nullptr;
  out = std::strtod(tok.c_str(), &end);
  return end != tok.c_str() && *end == '\0';
}

}  // namespace

std::vector<EdgeListEntry> read_edge_list(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw parse_error(path + ": cannot open file for reading");
  return parse_edge_list(in, path);
}

std::vector<EdgeListEntry> parse_edge_list(std::istream& in, const std::string& source) {
  std::vector<EdgeListEntry> out;
  std::string line;
  long lineno = 0;
  // (read_text_line: "\n", "\r\n" and "\r" end a line; a leading byte-order mark is skipped)
  while (read_text_line(in, line, lineno == 0)) {
    ++lineno;
    const std::string s = strip_comment(line);
    if (blank(s)) continue;
    const auto where = source + ":" + std::to_string(lineno) + ": ";
    std::istringstream is(s);
    std::vector<std::string> tok;
    for (std::string t; is >> t;) tok.push_back(t);
    if (tok.size() < 2 || tok.size() > 3)
      throw parse_error(where + "expected 'i j' or 'i j w', found " + std::to_string(tok.size()) + " field(s)");
    long long i = -1, j = -1;
    double w = 1.0;
    if (!parse_node_id(tok[0], i) || !parse_node_id(tok[1], j))
      throw parse_error(where + "expected two integer node ids, got '" + tok[0] + "' '" + tok[1] + "'");
    if (tok.size() == 3 && !parse_number(tok[2], w))
      throw parse_error(where + "expected a number as the weight, got '" + tok[2] + "'");
    if (i < 0 || j < 0)
      throw parse_error(where + "node ids must be >= 0 (0-based), got " + std::to_string(i) + " " + std::to_string(j));
    if (i >= max_dimension || j >= max_dimension)
      throw parse_error(where + "node id " + std::to_string(std::max(i, j)) +
                        " is above the limit max_dimension - 1 = " + std::to_string(max_dimension - 1));
    if (!std::isfinite(w) || !(w > 0))
      throw parse_error(where + "weight must be finite and > 0, got '" + tok[2] + "'");
    out.push_back({static_cast<Index>(i), static_cast<Index>(j), w});
  }
  return out;
}

void write_edge_list(const std::string& path, const std::vector<std::pair<Index, Index>>& edges) {
  std::ofstream out(path);
  if (!out) throw invalid_input("write_edge_list: cannot write " + path);
  out << "# coevo follower-follower edges: i j (0-based), weight 1\n";
  for (const auto& [i, j] : edges) out << i << ' ' << j << '\n';
}

SpMat read_matrix_market(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw parse_error(file + ": cannot open file for reading");
  return parse_matrix_market(in, file);
}

SpMat parse_matrix_market(std::istream& in, const std::string& path) {
  std::string line;
  long lineno = 1;
  if (!std::getline(in, line) || line.rfind("%%MatrixMarket", 0) != 0)
    throw parse_error(path + ":1: expected the '%%MatrixMarket matrix ...' banner");
  std::istringstream banner(line);
  std::string mm, object, layout, field, symmetry;
  banner >> mm >> object >> layout >> field >> symmetry;
  if (object != "matrix" || (layout != "coordinate" && layout != "array") ||
      (field != "real" && field != "integer") || (symmetry != "general" && symmetry != "symmetric"))
    throw parse_error(path + ":1: unsupported banner '" + line +
                      "' (supported: matrix coordinate|array real|integer general|symmetric)");
  while (std::getline(in, line)) {
    ++lineno;
    if (!line.empty() && line[0] == '%') continue;
    if (!blank(line)) break;
  }
  std::istringstream size(line);
  long long rows = -1, cols = -1, nnz = -1;
  size >> rows >> cols;
  if (layout == "coordinate") size >> nnz;
  if (rows < 0 || cols < 0 || (layout == "coordinate" && nnz < 0))
    throw parse_error(path + ":" + std::to_string(lineno) + ": expected the size line, got '" + line + "'");
  if (rows > max_dimension || cols > max_dimension)
    throw parse_error(path + ":" + std::to_string(lineno) + ": size " + std::to_string(rows) + " x " +
                      std::to_string(cols) + " is above the limit max_dimension = " + std::to_string(max_dimension));
  std::vector<Triplet> t;
  const bool sym = symmetry == "symmetric";
  if (sym && rows != cols)
    throw parse_error(path + ":" + std::to_string(lineno) + ": a symmetric matrix must be square, got " +
                      std::to_string(rows) + " x " + std::to_string(cols));
  auto trailing = [&](std::istringstream& is) {
    std::string rest;
    if (is >> rest)
      throw parse_error(path + ":" + std::to_string(lineno) + ": unexpected '" + rest + "' after the entry");
  };
  if (layout == "coordinate") {
    struct Position {
      long long col, row;
      long line;
    };
    std::vector<Position> seen;  // positions as given, to refuse an entry given twice
    for (long long k = 0; k < nnz; ++k) {
      if (!std::getline(in, line))
        throw parse_error(path + ": expected " + std::to_string(nnz) + " entries, found " + std::to_string(k));
      ++lineno;
      std::istringstream is(line);
      long long i = 0, j = 0;
      double v = 0;
      if (!(is >> i >> j >> v) || i < 1 || j < 1 || i > rows || j > cols || !std::isfinite(v))
        throw parse_error(path + ":" + std::to_string(lineno) + ": expected 'i j value' with 1 <= i <= " +
                          std::to_string(rows) + ", 1 <= j <= " + std::to_string(cols) +
                          " and a finite value, got '" + line + "'");
      trailing(is);
      if (sym && i < j)
        throw parse_error(path + ":" + std::to_string(lineno) + ": entry (" + std::to_string(i) + ", " +
                          std::to_string(j) + ") lies above the diagonal of a symmetric matrix (only the lower "
                          "triangle is stored)");
      seen.push_back({j, i, lineno});
      t.emplace_back(static_cast<int>(i - 1), static_cast<int>(j - 1), v);
      if (sym && i != j) t.emplace_back(static_cast<int>(j - 1), static_cast<int>(i - 1), v);
    }
    std::sort(seen.begin(), seen.end(), [](const Position& a, const Position& b) {
      return a.col != b.col ? a.col < b.col : a.row != b.row ? a.row < b.row : a.line < b.line;
    });
    for (std::size_t k = 1; k < seen.size(); ++k)
      if (seen[k].col == seen[k - 1].col && seen[k].row == seen[k - 1].row)
        throw parse_error(path + ":" + std::to_string(seen[k].line) + ": entry (" + std::to_string(seen[k].row) +
                          ", " + std::to_string(seen[k].col) + ") was already given on line " +
                          std::to_string(seen[k - 1].line));
  } else {
    for (long long j = 0; j < cols; ++j)
      for (long long i = sym ? j : 0; i < rows; ++i) {
        double v = 0;
        while (true) {
          if (!std::getline(in, line))
            throw parse_error(path + ": array ended early at entry (" + std::to_string(i + 1) + ", " +
                              std::to_string(j + 1) + ")");
          ++lineno;
          if (!blank(line)) break;
        }
        std::istringstream is(line);
        if (!(is >> v) || !std::isfinite(v))
          throw parse_error(path + ":" + std::to_string(lineno) + ": expected a finite value, got '" + line + "'");
        trailing(is);
        if (v != 0.0) {
          t.emplace_back(static_cast<int>(i), static_cast<int>(j), v);
          if (sym && i != j) t.emplace_back(static_cast<int>(j), static_cast<int>(i), v);
        }
      }
  }
  SpMat M(static_cast<Index>(rows), static_cast<Index>(cols));
  M.setFromTriplets(t.begin(), t.end());
  return M;
}

void write_matrix_market(const std::string& path, const SpMat& M) {
  std::FILE* fp = std::fopen(path.c_str(), "w");
  if (!fp) throw invalid_input("write_matrix_market: cannot write " + path);
  std::fprintf(fp, "%%%%MatrixMarket matrix coordinate real general\n");
  std::fprintf(fp, "%% written by coevo\n");
  std::fprintf(fp, "%lld %lld %lld\n", static_cast<long long>(M.rows()), static_cast<long long>(M.cols()),
               static_cast<long long>(M.nonZeros()));
  for (int k = 0; k < M.outerSize(); ++k)
    for (SpMat::InnerIterator it(M, k); it; ++it)
      std::fprintf(fp, "%lld %lld %.17g\n", static_cast<long long>(it.row() + 1),
                   static_cast<long long>(it.col() + 1), it.value());
  std::fclose(fp);
}

}  // namespace coevo::dynamics
