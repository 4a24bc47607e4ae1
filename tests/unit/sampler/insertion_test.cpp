// The insertion-index test (sampler/insertion.hpp; Fowlie, Handley & Su 2020): the Kolmogorov
// survival function against its tabulated critical values, the index bookkeeping, and on real
// runs: exact proposals pass, a random walk of a few steps on a correlated Gaussian is flagged.
#include "sampler/insertion.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "sampler/nested.hpp"
#include "sampler/test_problems.hpp"

namespace sublens::sampler {
namespace {

TEST(SamplerInsertion, KolmogorovSurvivalMatchesItsCriticalValues) {
  // Asymptotic critical values of the one-sample KS test (Smirnov 1948; e.g. Stephens 1970,
  // Table 1A): Q = 0.20, 0.10, 0.05, 0.01 at lambda = 1.0727, 1.2238, 1.3581, 1.6276.
  EXPECT_NEAR(kolmogorov_survival(1.0727), 0.20, 2e-4);
  EXPECT_NEAR(kolmogorov_survival(1.2238), 0.10, 2e-4);
  EXPECT_NEAR(kolmogorov_survival(1.3581), 0.05, 2e-4);
  EXPECT_NEAR(kolmogorov_survival(1.6276), 0.01, 2e-5);
  // The median of the Kolmogorov distribution is 0.8276.
  EXPECT_NEAR(kolmogorov_survival(0.8276), 0.5, 2e-4);
  EXPECT_DOUBLE_EQ(kolmogorov_survival(0.0), 1.0);
  EXPECT_LT(kolmogorov_survival(5.0), 1e-20);
}

TEST(SamplerInsertion, UniformIndicesPassAndPiledUpIndicesFail) {
  InsertionIndexTest uniform(10);
  for (int round = 0; round < 100; ++round)
    for (int i = 0; i < 10; ++i) uniform.add_index(i);
  EXPECT_EQ(uniform.total(), 1000);
  EXPECT_NEAR(uniform.ks_statistic(), 0.0, 1e-15);
  EXPECT_DOUBLE_EQ(uniform.p_value(), 1.0);
  EXPECT_NEAR(uniform.mean_fraction(), 0.5, 1e-15);
  EXPECT_NEAR(uniform.mean_z(), 0.0, 1e-12);

  InsertionIndexTest high(10);
  for (int round = 0; round < 100; ++round)
    for (int i = 5; i < 10; ++i) high.add_index(i);  // only the upper half
  EXPECT_NEAR(high.ks_statistic(), 0.5, 1e-15);  // F_n(4) = 0 against 0.5
  EXPECT_LT(high.p_value(), 1e-50);
  EXPECT_GT(high.mean_z(), 10.0);
}

TEST(SamplerInsertion, IndexCountsTheOtherLivePointsBelowAndHalfTheTies) {
  InsertionIndexTest test(5);
  const std::vector<double> live = {1.0, 3.0, 2.0, 2.0, 9.0};
  test.add(2.0, live, 2);  // slot 2 is the new point: below it 1.0, tied one (slot 3) -> 1 + 0
  test.add(5.0, live, 4);  // 1.0, 3.0, 2.0, 2.0 below -> 4
  test.add(0.5, live, 0);  // none below -> 0
  const std::vector<double> plateau = {2.0, 2.0, 2.0, 2.0, 2.0};
  test.add(2.0, plateau, 0);  // four ties -> 2
  EXPECT_EQ(test.counts(), (std::vector<std::int64_t>{1, 1, 1, 0, 1}));
}

TEST(SamplerInsertion, ExactProposalsPassAndAShortRandomWalkIsFlagged) {
  // Uniform draws in the bound (exact constrained-prior draws in low dimension) on a 3-D
  // Gaussian: the indices must look uniform.
  const TestProblem gaussian = make_test_problem("correlated-gaussian", 3, 0.9, 0.0);
  Settings exact;
  exact.live_points = 50;
  exact.dlogz = 0.5;
  exact.method = Method::kUniform;
  exact.quiet = true;
  const Result good = run_nested(gaussian.priors, gaussian.log_likelihood, exact);
  EXPECT_EQ(good.insertion.total(), good.iterations);  // every replacement counted
  EXPECT_GT(good.insertion.p_value(), 0.01);
  EXPECT_LT(std::abs(good.insertion.mean_z()), 3.0);

  // A random walk of 5 steps on a 10-D correlated Gaussian: new points stay near their start
  // and sit too high in ln L (measured: KS p 0.002, mean index 0.54 of the range, ln Z +5 nats
  // off the truth).
  const TestProblem correlated = make_test_problem("correlated-gaussian", 10, 0.9, 0.0);
  Settings walk = exact;
  walk.method = Method::kWalk;
  walk.slices = 5;
  const Result bad = run_nested(correlated.priors, correlated.log_likelihood, walk);
  EXPECT_GT(bad.log_z - correlated.truth, 2.0);
  EXPECT_LT(bad.insertion.p_value(), 0.01);
  EXPECT_GT(bad.insertion.mean_z(), 3.0);
}

}  // namespace
}  // namespace sublens::sampler
