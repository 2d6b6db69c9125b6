// Problem::factors that describe only some F_i of a block (BlockFactors::unfactored): the reduced
// QAP relaxation (reduce_to_face on the face of qap_relaxation.hpp) keeps factors for its short F_i
// and the entries of its long ones (the all-ones constraint, the row/column sums); the Schur matrix
// built from the mixed kernels must give the same run as the one built from the entries alone.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "coevo/core/errors.hpp"
#include "coevo/sdp/detail/ipm.hpp"
#include "coevo/sdp/facial_reduction.hpp"
#include "coevo/sdp/solver.hpp"
#include "qap_relaxation.hpp"

namespace {

using coevo::Status;
using coevo::sdp::Problem;

// The reduced problem of qap_relaxation(A, B) for a random instance of size n, by reduce_to_face on
// the face of qap_face_basis (the one qap_relaxation_reduced reduces to by its own QR).
coevo::sdp::ReducedProblem reduced_qap(int n, unsigned seed) {
  coevo::Mat A, B;
  coevo::test::qap_random_instance(n, seed, A, B);
  return coevo::sdp::reduce_to_face(coevo::test::qap_relaxation(A, B), {coevo::test::qap_face_basis(n)});
}

// Reference: the same problem with its entries only (no factors), and the independent reduction
// of qap_relaxation_reduced (its own QR of the constraints) for the value.
TEST(SdpPartialFactors, ReducedQapSameRunWithAndWithoutFactors) {
  for (const int n : {5, 6}) {
    const auto red = reduced_qap(n, 1);
    ASSERT_TRUE(red.valid) << red.why;
    const Problem& pf = red.problem;
    ASSERT_EQ(pf.factors.size(), 1u) << "n = " << n;
    const auto& bf = pf.factors[0];
    EXPECT_FALSE(bf.unfactored.empty()) << "n = " << n;  // the long F_i keep their entries
    EXPECT_LE(4 * static_cast<coevo::Index>(bf.unfactored.size()), pf.num_variables());
    Problem plain = pf;
    plain.factors.clear();
    coevo::sdp::Settings st;
    st.facial_reduction = coevo::sdp::FacialReduction::Off;
    const auto rp = coevo::sdp::solve(plain, st);
    ASSERT_EQ(rp.status, Status::Solved) << rp.message;
    coevo::Mat A, B;
    coevo::test::qap_random_instance(n, 1, A, B);
    const auto indep = coevo::sdp::solve(coevo::test::qap_relaxation_reduced(coevo::test::qap_relaxation(A, B), n), st);
    ASSERT_EQ(indep.status, Status::Solved) << indep.message;
    EXPECT_NEAR(rp.info.primal_objective, indep.info.primal_objective, 1e-6 * std::abs(indep.info.primal_objective));
    for (auto kern : {coevo::sdp::SchurKernel::Auto, coevo::sdp::SchurKernel::Factored}) {
      coevo::sdp::Settings sk = st;
      sk.schur_kernel = kern;
      const auto r = coevo::sdp::solve(pf, sk);
      const std::string what = "n = " + std::to_string(n) + ", kernel " + std::to_string(static_cast<int>(kern));
      EXPECT_EQ(r.status, Status::Solved) << what << ": " << r.message;
      EXPECT_EQ(r.info.iterations, rp.info.iterations) << what;
      EXPECT_NEAR(r.info.primal_objective, rp.info.primal_objective, 1e-7 * std::abs(rp.info.primal_objective)) << what;
      EXPECT_NEAR(r.info.dual_objective, rp.info.dual_objective, 1e-7 * std::abs(rp.info.dual_objective)) << what;
    }
  }
}

// The Schur matrix itself at a random positive definite pair (Y, X^{-1}): the mixed kernels (factored
// pairs, unfactored x factored by the classic kernels) against the entries-only build (the dense
// kernel F1), on the lower triangle the IPM factorises.
TEST(SdpPartialFactors, ReducedQapSchurMatrixAgrees) {
  for (const int n : {5, 6}) {
    const auto red = reduced_qap(n, 3);
    ASSERT_TRUE(red.valid) << red.why;
    ASSERT_EQ(red.problem.factors.size(), 1u);
    Problem plain = red.problem;
    plain.factors.clear();
    const coevo::Index r = red.problem.blocks[0].size;
    std::mt19937 gen(7);
    std::normal_distribution<double> g;
    auto spd = [&] {
      coevo::Mat G(r, r);
      for (coevo::Index a = 0; a < r; ++a)
        for (coevo::Index b = 0; b < r; ++b) G(a, b) = g(gen);
      return coevo::Mat(G * G.transpose() / static_cast<double>(r) + coevo::Mat::Identity(r, r));
    };
    const coevo::Mat Y = spd(), Xi = spd();
    auto schur = [&](const Problem& p, coevo::sdp::SchurKernel kern) {
      coevo::sdp::detail::Ipm<double> w;
      w.build(p);
      w.forced = kern;
      w.Y.blocks[0] = Y;
      w.Xinv.blocks[0] = Xi;
      w.schur();
      if (!p.factors.empty()) {
        EXPECT_TRUE(w.fast_kernels_in_use()) << "n = " << n << ": no Factored kernel chosen";
      }
      return coevo::Mat(w.M.triangularView<Eigen::Lower>());
    };
    const coevo::Mat ref = schur(plain, coevo::sdp::SchurKernel::Dense);
    for (auto kern : {coevo::sdp::SchurKernel::Auto, coevo::sdp::SchurKernel::Factored}) {
      const coevo::Mat M = schur(red.problem, kern);
      EXPECT_LE((M - ref).cwiseAbs().maxCoeff(), 1e-11 * ref.cwiseAbs().maxCoeff())
          << "n = " << n << ", kernel " << static_cast<int>(kern);
    }
  }
}

// A wrong description is still refused for the described F_i, and `unfactored` is validated.
TEST(SdpPartialFactors, ChecksTheDescribedAndValidatesTheList) {
  const auto red = reduced_qap(5, 2);
  ASSERT_TRUE(red.valid) << red.why;
  ASSERT_EQ(red.problem.factors.size(), 1u);
  const auto& bf = red.problem.factors[0];
  coevo::Index described = 0;
  for (coevo::Index i = 1; i <= red.problem.num_variables() && described == 0; ++i)
    if (!bf.terms[static_cast<std::size_t>(i)].empty()) described = i;
  ASSERT_GT(described, 0);
  Problem bad = red.problem;
  bad.factors[0].terms[static_cast<std::size_t>(described)][0].weight *= 1.001;
  EXPECT_THROW(coevo::sdp::solve(bad), coevo::invalid_input);
  Problem out = red.problem;
  out.factors[0].unfactored.push_back(out.num_variables() + 1);
  EXPECT_THROW(out.validate(), coevo::invalid_input);
  Problem with_terms = red.problem;
  with_terms.factors[0].unfactored.push_back(described);
  EXPECT_THROW(with_terms.validate(), coevo::invalid_input);
  // an unfactored F_i dropped from the list is then described by no terms: setup refuses it
  Problem dropped = red.problem;
  dropped.factors[0].unfactored.pop_back();
  EXPECT_THROW(coevo::sdp::solve(dropped), coevo::invalid_input);
}

}  // namespace
