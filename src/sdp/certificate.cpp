// Independent checks (include/coevo/sdp/certificate.hpp). Only problem data and the given
// variables are used.
#include "coevo/sdp/certificate.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace coevo::sdp {
namespace {

void check_structure(const Problem& p, const BlockMatrix& M, const char* name) {
  if (M.blocks.size() != p.blocks.size())
    throw invalid_input(std::string(name) + ": has " + std::to_string(M.blocks.size()) +
                        " blocks, the problem has " + std::to_string(p.blocks.size()));
  for (std::size_t k = 0; k < p.blocks.size(); ++k) {
    const auto n = p.blocks[k].size;
    const bool dense = p.blocks[k].kind == BlockKind::Dense;
    if (M.blocks[k].rows() != n || M.blocks[k].cols() != (dense ? n : 1))
      throw invalid_input(std::string(name) + ": block " + std::to_string(k) + " is " +
                          std::to_string(M.blocks[k].rows()) + "x" +
                          std::to_string(M.blocks[k].cols()) + ", expected " + std::to_string(n) +
                          "x" + std::to_string(dense ? n : 1));
  }
}

double frob(const std::vector<BlockSpec>& blocks, const BlockMatrix& M) {
  double s = 0.0;
  for (std::size_t k = 0; k < blocks.size(); ++k) s += M.blocks[k].squaredNorm();
  return std::sqrt(s);
}

double dot(const std::vector<BlockSpec>& blocks, const BlockMatrix& A, const BlockMatrix& B) {
  double s = 0.0;
  for (std::size_t k = 0; k < blocks.size(); ++k) s += A.blocks[k].cwiseProduct(B.blocks[k]).sum();
  return s;
}

double matrix_frob(const Problem& p, Index i) {
  Vec e = Vec::Zero(p.num_variables());
  if (i == 0) return frob(p.blocks, primal_slack(p, e, true));
  e(i - 1) = 1.0;
  return frob(p.blocks, primal_slack(p, e, false));
}

}  // namespace

std::vector<double> block_lambda_min(const std::vector<BlockSpec>& blocks, const BlockMatrix& M) {
  std::vector<double> out(blocks.size());
  for (std::size_t k = 0; k < blocks.size(); ++k) {
    const Mat& B = M.blocks[k];
    if (blocks[k].kind == BlockKind::Diagonal) {
      out[k] = B.minCoeff();
    } else {
      const Mat S = 0.5 * (B + B.transpose());
      Eigen::SelfAdjointEigenSolver<Mat> es(S, Eigen::EigenvaluesOnly);
      out[k] = es.info() == Eigen::Success ? es.eigenvalues()(0)
                                           : -std::numeric_limits<double>::infinity();
    }
  }
  return out;
}

double lambda_min(const std::vector<BlockSpec>& blocks, const BlockMatrix& M) {
  const auto v = block_lambda_min(blocks, M);
  return v.empty() ? 0.0 : *std::min_element(v.begin(), v.end());
}

SolutionCheck check_solution(const Problem& problem, const Vec& x, const BlockMatrix& Y,
                             const BlockMatrix* X_given) {
  problem.validate();
  if (x.size() != problem.num_variables())
    throw invalid_input("check_solution: x has size " + std::to_string(x.size()) +
                        ", expected m = " + std::to_string(problem.num_variables()));
  check_structure(problem, Y, "check_solution: Y");
  if (X_given) check_structure(problem, *X_given, "check_solution: X");

  SolutionCheck r;
  const BlockMatrix X = primal_slack(problem, x, true);
  Vec zero = Vec::Zero(problem.num_variables());
  const double f0_norm = frob(problem.blocks, primal_slack(problem, zero, true));
  const double c_norm = problem.c.norm();

  r.primal_objective = problem.c.dot(x);
  r.dual_objective = inner(problem, 0, Y);
  r.gap = r.primal_objective - r.dual_objective;
  r.rel_gap = std::abs(r.gap) / (1.0 + std::abs(r.primal_objective) + std::abs(r.dual_objective));
  r.complementarity = dot(problem.blocks, X, Y);
  Vec res(problem.num_variables());
  for (Index i = 0; i < problem.num_variables(); ++i) res(i) = inner(problem, i + 1, Y) - problem.c(i);
  r.dual_equation_residual = res.norm() / (1.0 + c_norm);
  r.lambda_min_X = block_lambda_min(problem.blocks, X);
  r.lambda_min_Y = block_lambda_min(problem.blocks, Y);
  r.min_lambda_X = *std::min_element(r.lambda_min_X.begin(), r.lambda_min_X.end());
  r.min_lambda_Y = *std::min_element(r.lambda_min_Y.begin(), r.lambda_min_Y.end());
  for (std::size_t k = 0; k < problem.blocks.size(); ++k) {
    const bool dense = problem.blocks[k].kind == BlockKind::Dense;
    const double allowance =
        dense ? double(problem.blocks[k].size) * std::numeric_limits<double>::epsilon() / 2 * Y.blocks[k].norm() : 0.0;
    if (!(r.lambda_min_Y[k] >= -allowance)) r.Y_psd_within_rounding = false;
  }
  // (a NaN eigenvalue is an unbounded violation: std::max(0.0, NaN) would return 0)
  const auto violation = [](double lambda_min) {
    return std::isnan(lambda_min) ? std::numeric_limits<double>::infinity() : std::max(0.0, -lambda_min);
  };
  r.primal_cone_violation = violation(r.min_lambda_X) / (1.0 + f0_norm);
  r.dual_cone_violation = violation(r.min_lambda_Y) / (1.0 + c_norm);
  if (X_given) {
    double s = 0.0;
    for (std::size_t k = 0; k < problem.blocks.size(); ++k)
      s += (X_given->blocks[k] - X.blocks[k]).squaredNorm();
    r.slack_residual = std::sqrt(s) / (1.0 + f0_norm);
  }
  return r;
}

double tolerance_merit(const SolutionCheck& c, double eps_feas, double eps_gap) {
  // (each term checked: std::max drops a NaN that is not its first argument)
  const double terms[] = {c.slack_residual / eps_feas, c.primal_cone_violation / eps_feas,
                          c.dual_cone_violation / eps_feas, c.dual_equation_residual / eps_feas, c.rel_gap / eps_gap};
  double merit = 0.0;
  for (const double t : terms) {
    if (!std::isfinite(t)) return std::numeric_limits<double>::infinity();
    merit = std::max(merit, t);
  }
  return merit;
}

bool PrimalInfeasibilityCheck::valid(double tol) const {
  return f0_dot_y > 0.0 && equation_residual <= tol * f_scale && lambda_min >= -tol;
}

PrimalInfeasibilityCheck check_primal_infeasibility(const Problem& problem, const BlockMatrix& Y) {
  problem.validate();
  check_structure(problem, Y, "check_primal_infeasibility: Y");
  PrimalInfeasibilityCheck r;
  r.f0_dot_y = inner(problem, 0, Y);
  const double t = r.f0_dot_y > 0.0 ? r.f0_dot_y : 1.0;
  Vec res(problem.num_variables());
  double fmax = 0.0;
  for (Index i = 0; i < problem.num_variables(); ++i) {
    res(i) = inner(problem, i + 1, Y);
    fmax = std::max(fmax, matrix_frob(problem, i + 1));
  }
  r.equation_residual = res.norm() / t;
  r.lambda_min = lambda_min(problem.blocks, Y) / t;
  r.f_scale = 1.0 + fmax;
  return r;
}

bool DualInfeasibilityCheck::valid(double tol) const { return c_dot_x < 0.0 && lambda_min >= -tol; }

DualInfeasibilityCheck check_dual_infeasibility(const Problem& problem, const Vec& x) {
  problem.validate();
  if (x.size() != problem.num_variables())
    throw invalid_input("check_dual_infeasibility: x has size " + std::to_string(x.size()) +
                        ", expected m = " + std::to_string(problem.num_variables()));
  DualInfeasibilityCheck r;
  r.c_dot_x = problem.c.dot(x);
  const double t = r.c_dot_x < 0.0 ? -r.c_dot_x : 1.0;
  r.lambda_min = lambda_min(problem.blocks, primal_slack(problem, x, false)) / t;
  return r;
}

}  // namespace coevo::sdp
