// Exact frequency-domain light-touch design (paper eq:LMI_test via the KYP lemma): the parts that
// are not templates (names, settings validation) and the double entry points. The algorithm is in
// include/coevo/certificate/detail/exact_*_impl.hpp, compiled by exact_design_instantiations*.cpp.
// Derivation and the choice of algorithms: docs/exact-design.md.
#include "coevo/certificate/exact_design.hpp"

#include <sstream>

#include "coevo/certificate/detail/exact_kernels.hpp"

namespace coevo::certificate {

std::string to_string(HMethod m) {
  switch (m) {
    case HMethod::Auto: return "auto";
    case HMethod::TwoPoint: return "two-point";
    case HMethod::LevelSet: return "level-set";
    case HMethod::Sweep: return "sweep";
  }
  return "?";
}

std::string to_string(SolveMethod m) {
  switch (m) {
    case SolveMethod::Auto: return "auto";
    case SolveMethod::Dense: return "dense";
    case SolveMethod::Cholmod: return "cholmod";
    case SolveMethod::BlockCg: return "block-cg";
  }
  return "?";
}

std::string to_string(Backing b) {
  switch (b) {
    case Backing::None: return "none";
    case Backing::RiccatiLmi: return "riccati-lmi";
    case Backing::FrequencyBound: return "frequency-bound";
  }
  return "?";
}

std::optional<std::string> ExactSettings::validate() const {
  auto bad = [](const char* field, double v, const char* expect) {
    std::ostringstream os;
    os << field << " must be " << expect << ", got " << v;
    return std::optional<std::string>(os.str());
  };
  if (!(fill_ratio_max > 0)) return bad("fill_ratio_max", fill_ratio_max, "> 0");
  if (!(cg_tol > 0 && cg_tol < 1)) return bad("cg_tol", cg_tol, "in (0, 1)");
  if (cg_max_iter < 1) return bad("cg_max_iter", cg_max_iter, ">= 1");
  if (!(level_set_tol > 0 && level_set_tol < 1)) return bad("level_set_tol", level_set_tol, "in (0, 1)");
  if (level_set_max_iter < 1) return bad("level_set_max_iter", level_set_max_iter, ">= 1");
  if (!(unit_circle_tol > 0 && unit_circle_tol < 1)) return bad("unit_circle_tol", unit_circle_tol, "in (0, 1)");
  if (sweep_points < 2) return bad("sweep_points", sweep_points, ">= 2");
  if (sweep_max_evaluations < sweep_points) return bad("sweep_max_evaluations", sweep_max_evaluations, ">= sweep_points");
  if (!(sweep_rel_gap > 0)) return bad("sweep_rel_gap", sweep_rel_gap, "> 0");
  if (!(root_tol > 0 && root_tol < 1)) return bad("root_tol", root_tol, "in (0, 1)");
  if (root_max_iter < 1) return bad("root_max_iter", root_max_iter, ">= 1");
  if (monotonicity_checks < 0) return bad("monotonicity_checks", monotonicity_checks, ">= 0");
  if (cholmod_analyze_max_n < 0) return bad("cholmod_analyze_max_n", static_cast<double>(cholmod_analyze_max_n), ">= 0");
  if (riccati_max_n < 0) return bad("riccati_max_n", static_cast<double>(riccati_max_n), ">= 0");
  if (!(certificate_margin > 0 && certificate_margin < 0.5)) return bad("certificate_margin", certificate_margin, "in (0, 0.5)");
  if (!(riccati_lmi_margin >= 0 && riccati_lmi_margin < 1e-3)) return bad("riccati_lmi_margin", riccati_lmi_margin, "in [0, 1e-3)");
  if (!(riccati_safety >= 1 && riccati_safety <= 1e8)) return bad("riccati_safety", riccati_safety, "in [1, 1e8]");
  if (lanczos_max_iter < 2) return bad("lanczos_max_iter", lanczos_max_iter, ">= 2");
  if (!(lanczos_tol > 0)) return bad("lanczos_tol", lanczos_tol, "> 0");
  if (!(symmetry_tol >= 0)) return bad("symmetry_tol", symmetry_tol, ">= 0");
  if (!(krylov_tol > 0 && krylov_tol < 1e-2)) return bad("krylov_tol", krylov_tol, "in (0, 1e-2)");
  if (krylov_max_steps < 5) return bad("krylov_max_steps", krylov_max_steps, ">= 5");
  if (!(krylov_check_tol > 0)) return bad("krylov_check_tol", krylov_check_tol, "> 0");
  return std::nullopt;
}

ExactResult exact_design(const Mat& A, const Mat& B, int N, double theta_hat, EtaFunction eta,
                         double rho, const ExactSettings& s) {
  ExactDesigner d(s);
  d.setup(A, B, N, theta_hat, std::move(eta));
  return d.solve(rho);
}

ExactResult exact_design(const SpMat& A, const Mat& B, int N, double theta_hat, EtaFunction eta,
                         double rho, const ExactSettings& s) {
  ExactDesigner d(s);
  d.setup(A, B, N, theta_hat, std::move(eta));
  return d.solve(rho);
}

Mat kyp_lmi_test_matrix(const Mat& A, const Mat& B, int N, const Mat& X, double lambda, double c, double omega,
                        double rho) {
  return detail::kyp_lmi_test_matrix<double>(A, B, N, X, lambda, c, omega, rho);
}

bool kyp_check_lmi_test(const Mat& A, const Mat& B, int N, const Mat& X, double lambda, double c, double omega,
                        double rho, double* max_eig, double tol, double safety) {
  return detail::kyp_check_lmi_test<double>(A, B, N, X, lambda, c, omega, rho, max_eig, tol, safety);
}

}  // namespace coevo::certificate
