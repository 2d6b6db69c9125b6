// Games from files in the `gnep-anchor/1` JSON format (docs/gne.md describes it; the
// shared gnep/ test set outside the repository is its specification). Expressions (params, defs, cost, F, g) are evaluated with muparser (a PRIVATE
// dependency of libcoevo): `x[k]` is renamed to a muparser variable, nothing else is rewritten. Double only.
//
//   auto prob = coevo::gne::read_gnep_file("harker1991.json");   // throws parse_error
//   if (!prob.variational_reformulation()) ...                  // gnep_player_convex
//   coevo::gne::SolodovTseng<coevo::gne::FileGame> st;
//   auto r = st.solve(*prob.game, coevo::Vec());                 // no external state (n = 0)
#pragma once
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "coevo/core/types.hpp"
#include "coevo/gne/game.hpp"
#include "coevo/gne/sets.hpp"

namespace coevo::gne {

enum class ProblemClass { JointlyConvexGnep, Nep, GnepPlayerConvex, Vi };
struct FileProblem;

/// A game read from a file: pseudo-gradient and costs from expressions, local sets from `bounds`
/// (a Box per player, or a ConvexSet when the player has `local_nonlinear` constraints), shared
/// constraints from `shared_linear`, `shared_linear_eq`, `shared_nonlinear` and (as rows that
/// involve one player only) `local_linear`. No external state: state_dimension() = 0.
class FileGame {
 public:
  FileGame();
  ~FileGame();
  FileGame(FileGame&&) noexcept;
  FileGame& operator=(FileGame&&) noexcept;
  FileGame(const FileGame&) = delete;
  FileGame& operator=(const FileGame&) = delete;

  [[nodiscard]] Index num_agents() const;
  [[nodiscard]] Index block_offset(Index i) const;
  [[nodiscard]] Index block_size(Index i) const;
  [[nodiscard]] Index dimension() const;
  [[nodiscard]] Index state_dimension() const { return 0; }
  [[nodiscard]] const ProductSet& local_set() const;
  [[nodiscard]] const SharedConstraints& shared_constraints() const;
  void pseudo_gradient(const Vec& y, const Vec& x, Vec& out) const;
  /// theta_i(y); throws invalid_input for class `vi` (no costs).
  [[nodiscard]] double cost(Index i, const Vec& y, const Vec& x) const;
  [[nodiscard]] bool has_costs() const;
  /// Exact when the file gives F_affine (eta, ell of M); otherwise a local estimate from a
  /// central-difference Jacobian at the point set by set_estimation_point (default: P_Y(1)).
  [[nodiscard]] MonotonicityConstants constants() const;
  void set_estimation_point(const Vec& y);
  [[nodiscard]] bool is_affine() const;
  /// d^2 theta_i / d y_i^2 = the i-th diagonal block of F_affine.M (quadratic_costs() only).
  [[nodiscard]] Mat agent_hessian(Index i) const;
  /// True when F is affine and costs are given: best responses are QPs (exact, in house).
  [[nodiscard]] bool quadratic_costs() const { return is_affine() && has_costs(); }

  struct Impl;

 private:
  std::unique_ptr<Impl> m;
  friend FileProblem parse_gnep(const std::string& text, const std::string& source);
};

/// A published point of the file.
struct ReferencePoint {
  std::string label;
  Vec x;
  std::string variational;  ///< "true", "false", "approx", "n/a"
};

struct FileProblem {
  std::string id, title, path;
  ProblemClass problem_class = ProblemClass::JointlyConvexGnep;
  std::unique_ptr<FileGame> game;
  // acceptance data of the file (for tests and the CLI; never used by the solvers)
  std::optional<Vec> computed_x;
  double tol_x_abs = 1e-6, tol_residual = 1e-8;
  std::vector<ReferencePoint> references;
  std::vector<std::string> player_names;

  /// False for gnep_player_convex: coupling constraints differ across players, so there is no
  /// VI (v-GNE) reformulation.
  [[nodiscard]] bool variational_reformulation() const { return problem_class != ProblemClass::GnepPlayerConvex; }
};

/// Reads and validates a gnep-anchor/1 file. Throws parse_error naming the file and the key.
/// For gnep_player_convex problems `game` is still built (without the player constraints).
FileProblem read_gnep_file(const std::filesystem::path& path);

/// The same from memory: `text` is the file's content, `source` names it in messages (and gives
/// the default id, its stem). Opens no file. Sizes are bounded by the data present (n by the
/// length of F, matrix rows checked before allocation). Throws parse_error.
FileProblem parse_gnep(const std::string& text, const std::string& source);

[[nodiscard]] std::string to_string(ProblemClass c);

}  // namespace coevo::gne
