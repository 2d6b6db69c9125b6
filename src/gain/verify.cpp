// Independent verification of a gain (coevo/gain/verify.hpp).
#include "coevo/gain/verify.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <sstream>

#include "coevo/certificate/light_touch.hpp"
#include "coevo/coevolution/coevolution.hpp"
#include "coevo/core/errors.hpp"
#include "coevo/gne/extragradient.hpp"
#include "coevo/lmi/model.hpp"
#include "coevo/sdp/sdpa_io.hpp"

namespace coevo::gain {
namespace {

double lambda_min_sym(const Mat& S) {
  Eigen::SelfAdjointEigenSolver<Mat> es(0.5 * (S + S.transpose()), Eigen::EigenvaluesOnly);
  return es.eigenvalues()(0);
}

}  // namespace

double mi_lambda_max(const Mat& A, const Mat& BK, const Mat& X, double lambda, double c, double rho) {
  const Index n = A.rows(), p = BK.cols();
  Mat M(n + p, n + p);
  const Mat XA = X * A, XB = X * BK;
  M.topLeftCorner(n, n) = A.transpose() * XA - rho * rho * X + lambda * c * c * Mat::Identity(n, n);  // eq:MI
  M.topRightCorner(n, p) = A.transpose() * XB;
  M.bottomLeftCorner(p, n) = XB.transpose() * A;
  M.bottomRightCorner(p, p) = BK.transpose() * XB - lambda * Mat::Identity(p, p);
  Eigen::SelfAdjointEigenSolver<Mat> es(0.5 * (M + M.transpose()), Eigen::EigenvaluesOnly);
  return es.eigenvalues()(n + p - 1);
}

GainVerification verify_gain(const GainModel& model, const Mat& K, double rho, const GainCertificate& cert,
                             const VerifySettings& s) {
  model.check_gain(K, "gain::verify_gain");
  GainVerification v;
  std::ostringstream msg;
  const Mat A = Mat(model.A());
  const Mat BK = model.B() * K;
  const double c = cert.c > 0 ? cert.c : std::max(cert.theta, 1e-300) / cert.eta;
  if (cert.X.size() > 0) {
    v.kyp_check = certificate::kyp_check_lmi_test(A, BK, 1, cert.X, 1.0, c, 1.0, rho);  // (a)
    msg << "eq:LMI_test on the certificate's X: " << (v.kyp_check ? "proven" : "NOT proven") << "; ";
  }
  Mat X_bound = cert.X;
  double lambda_bound = 1.0;
  if (s.sdp && model.n() <= s.sdp_max_n && cert.eta > 0) {  // (b)
    certificate::LightTouchProblem lt;
    lt.A = A;
    lt.B = BK;
    lt.N = 1;
    lt.theta_hat = std::max(cert.theta, 1e-300);
    lt.eta = certificate::constant_eta(cert.eta);
    lt.constants_source = "theta(K), eta(K) of the game at K (gain::GainModel)";
    certificate::Settings cs;
    if (!s.sdpa_path.empty()) {
      const std::string path = s.sdpa_path;
      cs.backend = [path](const sdp::Problem& P) {
        sdp::write_sdpa(P, std::filesystem::path(path));
        return lmi::default_backend()(P);
      };
    }
    const auto crt = certificate::certify_light_touch(lt, 1.0, rho, cs);  // eq:LMI_test at omega = 1 = eq:LMI at K
    v.sdp_run = true;
    v.sdp_verified = crt.verified;
    v.sdp_margin = crt.margin;
    if (crt.X.size() > 0) {
      const Mat Xs = 0.5 * (crt.X + crt.X.transpose());
      v.mi_lambda_max = mi_lambda_max(A, BK, Xs, crt.lambda, c, rho);
      v.X_lambda_min = lambda_min_sym(Xs);
      v.X_cholesky = Eigen::LLT<Mat>(Xs).info() == Eigen::Success;
      if (X_bound.size() == 0 && crt.verified) {
        X_bound = Xs;
        lambda_bound = crt.lambda;
      }
    }
    msg << "SDP (eq:LMI at K): " << (crt.verified ? "verified" : "not verified") << ", margin " << crt.margin
        << ", eq:MI lambda_max " << v.mi_lambda_max << ", lambda_min(X) " << v.X_lambda_min << "; ";
    if (s.csdp) {
      cs.backend = lmi::csdp_backend();
      try {
        const auto peer = certificate::certify_light_touch(lt, 1.0, rho, cs);
        v.csdp_run = true;
        v.csdp_verified = peer.verified;
        v.csdp_message = peer.message;
      } catch (const backend_unavailable& e) {
        v.csdp_message = std::string("csdp unavailable: ") + e.what();
      }
      msg << "csdp: " << (v.csdp_run ? (v.csdp_verified ? "verified" : "not verified") : v.csdp_message) << "; ";
    }
  }
  (void)lambda_bound;
  if (s.simulate) {  // (c)
    const auto pb = model.problem_at(K);
    gne::Settings gs;
    gs.eps_abs = s.gne_eps;
    coevolution::Settings cs;
    cs.max_iter = s.max_steps;
    cs.eps = s.eps;
    coevolution::CoEvolution loop(problem::make_game(pb, 1.0), gne::SolodovTseng<gne::QuadraticGame>(gs), cs);
    const auto& r = loop.run(pb.initial_state());
    v.simulated = true;
    v.converged = r.converged;
    v.steps = r.steps;
    v.observed_rate = r.observed_rate;
    v.state_constraint_active = r.state_constraint_active;
    const Vec xs = r.equilibrium.done ? r.equilibrium.x_star : r.x_final;
    if (X_bound.size() > 0 && !r.trajectory.empty()) {
      Eigen::SelfAdjointEigenSolver<Mat> es(0.5 * (X_bound + X_bound.transpose()), Eigen::EigenvaluesOnly);
      const double cond = es.eigenvalues().maxCoeff() / es.eigenvalues().minCoeff();
      const double e0 = (r.trajectory.front().x - xs).norm();
      v.bound_holds = es.eigenvalues().minCoeff() > 0;
      double rk = 1.0;
      for (const auto& st : r.trajectory) {
        const double e = (st.x - xs).norm();
        // ||x_k - x*|| <= sqrt(cond X) rho^k ||x_0 - x*|| (th:stability's proof), up to the loop's eps
        if (e > std::sqrt(cond) * rk * e0 * (1 + 1e-9) + 10 * s.eps) v.bound_holds = false;
        rk *= rho;
      }
    }
    msg << "co-evolution: " << (r.converged ? "converged" : "NOT converged") << " in " << r.steps << " steps, observed rate "
        << r.observed_rate << " (rho " << rho << ")" << (v.bound_holds ? ", th:stability bound holds" : "");
  }
  v.message = msg.str();
  return v;
}

}  // namespace coevo::gain
