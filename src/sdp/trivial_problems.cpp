// SDPs answered without iterations (include/coevo/sdp/detail/trivial_problems.hpp).
#include "coevo/sdp/detail/trivial_problems.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdio>
#include <limits>
#include <ostream>
#include <string>

#include "coevo/core/log.hpp"

namespace coevo::sdp::detail {
namespace {

std::string g(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

}  // namespace

std::optional<Result> solve_without_variables(const Problem& p, const Settings& settings) {
  if (p.num_variables() != 0) return std::nullopt;
  constexpr double u = std::numeric_limits<double>::epsilon() / 2;  // unit roundoff 2^-53
  Result r;
  r.x = Vec(0);
  r.X = primal_slack(p, r.x);  // -F_0
  r.Y = BlockMatrix::zeros(p.blocks);
  r.info.iterations = 0;
  // The first block where -F_0 is not ⪰ 0 beyond rounding, with the unit vector v of the certificate.
  for (std::size_t k = 0; k < p.blocks.size(); ++k) {
    const Mat& Xk = r.X.blocks[k];
    const Index n = p.blocks[k].size;
    Vec v = Vec::Zero(n);
    double lambda = 0.0;  // lambda_min(-F_0 | block k)
    if (p.blocks[k].kind == BlockKind::Diagonal) {
      Index j = 0;
      lambda = Xk.col(0).minCoeff(&j);
      if (!(lambda < 0.0)) continue;
      v(j) = 1.0;
    } else {
      // Eigen's solver scales the block by its largest entry first: no overflow at any magnitude.
      Eigen::SelfAdjointEigenSolver<Mat> es(Xk);
      if (es.info() != Eigen::Success) return std::nullopt;  // (not expected: the IPM then decides)
      lambda = es.eigenvalues()(0);
      const double rounding = static_cast<double>(n) * u * Xk.stableNorm();  // (norm() overflows above 1e154)
      if (!(lambda < -rounding)) continue;
      v = es.eigenvectors().col(0);
    }
    const double f = -(v.dot(p.blocks[k].kind == BlockKind::Diagonal ? Vec(Xk.col(0).cwiseProduct(v)) : Vec(Xk * v)));
    if (!(f > 0.0)) continue;  // (rounding: the block is ⪰ 0 as far as double can tell)
    r.certificate_Y = BlockMatrix::zeros(p.blocks);
    Mat& Yk = r.certificate_Y.blocks[k];
    if (p.blocks[k].kind == BlockKind::Diagonal)
      Yk.col(0) = v.cwiseProduct(v) / f;
    else
      Yk = v * v.transpose() / f;
    r.status = Status::PrimalInfeasible;
    r.message = "m = 0: -F_0 is not positive semidefinite (block " + std::to_string(k + 1) + ": lambda_min = " +
                g(lambda) + "), so (P) has no feasible point: Farkas certificate Y = v v' / (v'F_0 v) with <F_0, Y> = 1 "
                "((D) is unbounded); decided exactly, no iterations";
    r.info.primal_objective = std::numeric_limits<double>::quiet_NaN();
    r.info.dual_objective = std::numeric_limits<double>::quiet_NaN();  // (D) is unbounded
    if (settings.verbose) log_stream(settings.log) << r.message << "\n";
    return r;
  }
  r.status = Status::Solved;
  r.message = "optimal: m = 0 and -F_0 is positive semidefinite, so x = () is feasible with value 0 and Y = 0 is "
              "optimal for (D) (<F_0, Y> <= 0 for every Y >= 0); decided exactly, no iterations";
  r.info.primal_objective = 0.0;
  r.info.dual_objective = 0.0;
  r.info.rel_gap = 0.0;
  r.info.primal_infeasibility = 0.0;
  r.info.dual_infeasibility = 0.0;
  r.info.mu = 0.0;
  if (settings.verbose) log_stream(settings.log) << r.message << "\n";
  return r;
}

}  // namespace coevo::sdp::detail
