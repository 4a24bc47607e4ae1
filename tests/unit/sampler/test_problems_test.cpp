// The benchmark problems' stated truths against brute-force integration here (not the
// formulas in test_problems.cpp): the twisted Gaussian's ln Z and E_post[ln L].
#include "sampler/test_problems.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace sublens::sampler {
namespace {

TEST(SamplerTestProblems, TwistedGaussianTruthsMatchAMidpointGridOverTheBox) {
  for (const double twist : {0.0, 0.5}) {
    const TestProblem p = make_test_problem("twisted-gaussian", 2, 0.9, twist);
    ASSERT_EQ(p.priors.size(), 2u);
    // Midpoint rule over the prior box: Z = (1/V) int L, E[ln L] = int L ln L / int L. The
    // thin direction (x2 | x1, sd 1) gets cells of 0.02 and x1 (sd 3) cells of 0.01.
    const double a1 = p.priors[0].from_unit(0.0), b1 = p.priors[0].from_unit(1.0);
    const double a2 = p.priors[1].from_unit(0.0), b2 = p.priors[1].from_unit(1.0);
    const int n1 = static_cast<int>((b1 - a1) / 0.01), n2 = static_cast<int>((b2 - a2) / 0.02);
    const double h1 = (b1 - a1) / n1, h2 = (b2 - a2) / n2;
    double mass = 0.0, moment = 0.0;
    for (int i = 0; i < n1; ++i) {
      for (int j = 0; j < n2; ++j) {
        const double log_l = p.log_likelihood({a1 + (i + 0.5) * h1, a2 + (j + 0.5) * h2});
        const double l = std::exp(log_l);
        mass += l;
        moment += l * log_l;
      }
    }
    const double log_z = std::log(mass * h1 * h2) - std::log((b1 - a1) * (b2 - a2));
    EXPECT_NEAR(p.truth, log_z, 1e-4) << "twist " << twist;
    EXPECT_NEAR(p.posterior_mean_log_likelihood, moment / mass, 1e-3) << "twist " << twist;
  }
}

TEST(SamplerTestProblems, ExtraTwistedDimensionsAreStandardNormalInTenWideBoxes) {
  const TestProblem two = make_test_problem("twisted-gaussian", 2);
  const TestProblem five = make_test_problem("twisted-gaussian", 5);
  // Each extra N(0, 1) axis in [-5, 5] adds -ln 10 to ln Z and -1/2 - ln(2 pi)/2 to E[ln L].
  EXPECT_NEAR(five.truth - two.truth, -3.0 * std::log(10.0), 1e-12);
  EXPECT_NEAR(five.posterior_mean_log_likelihood - two.posterior_mean_log_likelihood,
              3.0 * (-0.5 - 0.5 * std::log(2.0 * M_PI)), 1e-12);
  EXPECT_NEAR(five.log_likelihood({0.0, 0.0, 1.0, 0.0, 0.0}) - two.log_likelihood({0.0, 0.0}),
              -0.5 - 1.5 * std::log(2.0 * M_PI), 1e-12);
}

}  // namespace
}  // namespace sublens::sampler
