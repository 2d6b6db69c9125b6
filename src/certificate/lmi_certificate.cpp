// Shared pieces of the LMI certificates (include/coevo/certificate/lmi_certificate.hpp).
#include "coevo/certificate/lmi_certificate.hpp"

#include <cmath>

#include "common.hpp"

namespace coevo::certificate {

std::optional<std::string> Settings::validate() const {
  if (!(lambda_cap > 0.0) || !std::isfinite(lambda_cap))
    return "Settings::lambda_cap must be positive and finite, got " + std::to_string(lambda_cap);
  if (!(trace_cap > 0.0) || !std::isfinite(trace_cap))
    return "Settings::trace_cap must be positive and finite, got " + std::to_string(trace_cap);
  if (!(verify_rel_tol > 0.0) || !(verify_rel_tol < 1e-2))
    return "Settings::verify_rel_tol must lie in (0, 1e-2), got " + std::to_string(verify_rel_tol);
  return std::nullopt;
}

namespace detail {

void check_settings(const Settings& s) {
  if (auto bad = s.validate()) throw invalid_input(*bad);
}

lmi::SdpBackend backend_of(const Settings& s) { return s.backend ? s.backend : lmi::default_backend(); }

void normalize(lmi::Model& m, const lmi::Variable& X, const lmi::Variable& lambda,
               bool lambda_unbounded, const Settings& s) {
  const auto n = static_cast<double>(X.n);
  if (s.normalization == Normalization::TraceX) {
    m.add_equality(lmi::trace(X), n);  // w.l.o.g.: the feasible set is a cone, trace(X) > 0
    m.add_nonnegative(lmi::value(lambda), false, "lambda >= 0");
    if (lambda_unbounded) {
      lmi::LinearForm cap = lmi::value(lambda);
      for (auto& t : cap.terms) t.second = -1.0;
      cap.constant = s.lambda_cap * n;
      m.add_nonnegative(cap, false, "lambda <= lambda_cap * n");
    }
  } else {
    m.add_equality(lmi::value(lambda), 1.0);  // the paper's remark
    lmi::LinearForm cap = lmi::trace(X);
    for (auto& t : cap.terms) t.second = -t.second;
    cap.constant = s.trace_cap * n;
    m.add_nonnegative(cap, false, "trace(X) <= trace_cap * n");
  }
  m.maximize_margin();
}

double condition_number_spd(const Mat& X) {
  Eigen::SelfAdjointEigenSolver<Mat> es(0.5 * (X + X.transpose()), Eigen::EigenvaluesOnly);
  const double lo = es.eigenvalues()(0), hi = es.eigenvalues()(X.rows() - 1);
  return lo > 0.0 ? hi / lo : std::numeric_limits<double>::infinity();
}

double spectral_radius_dense(const Mat& A) {
  Eigen::EigenSolver<Mat> es(A, false);
  return es.eigenvalues().cwiseAbs().maxCoeff();
}

void fill_from_solution(LmiTestResult& c, const lmi::Solution& s) {
  c.status = s.sdp.status;
  c.solver_margin = s.solver_margin;
  c.sdp_variables = s.sdp_variables;
  c.sdp_dimension = s.sdp_dimension;
  c.message = std::string(to_string(s.sdp.status)) + " (" + s.sdp.message + "); " + s.verification.message;
}

}  // namespace detail
}  // namespace coevo::certificate
