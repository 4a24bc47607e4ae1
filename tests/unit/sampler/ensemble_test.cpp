// The stretch-move ensemble (sampler/ensemble.hpp) against Gaussians whose moments are known,
// its independence of the thread count, and the nested run's refinement (Settings::ensemble).
#include "sampler/ensemble.hpp"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "sampler/nested.hpp"
#include "sampler/random.hpp"
#include "sampler/test_problems.hpp"

namespace sublens::sampler {
namespace {

// A correlated Gaussian on the unit cube, centre 0.5, sd 0.05 per axis, correlation rho between
// neighbours' (x_0, x_1) pair; the cube holds it to < 1e-20.
struct CubeGaussian {
  int dim;
  double sd = 0.05, rho = 0.8;
  double operator()(const Vector& u, std::int64_t& calls) const {
    for (int i = 0; i < dim; ++i)
      if (u[i] < 0 || u[i] > 1) return -kInfinity;
    ++calls;
    const double a = (u[0] - 0.5) / sd, b = (u[1] - 0.5) / sd;
    double sum = (a * a - 2 * rho * a * b + b * b) / (1 - rho * rho);
    for (int i = 2; i < dim; ++i) sum += std::pow((u[i] - 0.5) / sd, 2);
    return -0.5 * sum;
  }
};

// Walkers started in a ball 5 times too narrow (the nested run's failure mode, exaggerated),
// with their ln L.
struct Starts {
  std::vector<Vector> unit;
  std::vector<double> log_likelihood;
};
Starts narrow_starts(const CubeGaussian& target, int walkers, std::uint64_t seed) {
  Random random(seed, StreamPurpose::kInitialLivePoints, 0);
  Starts starts;
  for (int k = 0; k < walkers; ++k) {
    Vector x(target.dim);
    for (int i = 0; i < target.dim; ++i) x[i] = 0.5 + 0.2 * target.sd * random.normal();
    std::int64_t calls = 0;
    starts.log_likelihood.push_back(target(x, calls));
    starts.unit.push_back(x);
  }
  return starts;
}

TEST(SamplerEnsemble, RelaxesANarrowStartToTheGaussiansMomentsAndCorrelation) {
  const int dim = 8;
  const CubeGaussian target{dim};
  const EnsembleSettings settings{.steps = 2000};
  const int walkers = ensemble_walkers(dim, settings);
  EXPECT_EQ(walkers, 16);
  const Starts starts = narrow_starts(target, walkers, 3);
  const EnsembleRun run = run_stretch_ensemble(target, starts.unit, starts.log_likelihood, settings, 7, 1);
  ASSERT_EQ(run.unit.size(), static_cast<std::size_t>(walkers * settings.steps / 2));
  EXPECT_EQ(run.calls, static_cast<std::int64_t>(walkers) * settings.steps);  // the cube holds every proposal
  EXPECT_GT(run.acceptance, 0.2);
  EXPECT_LT(run.acceptance, 0.8);
  const double n = static_cast<double>(run.unit.size());
  for (int i = 0; i < dim; ++i) {
    double mean = 0, var = 0;
    for (const auto& x : run.unit) mean += x[i];
    mean /= n;
    for (const auto& x : run.unit) var += (x[i] - mean) * (x[i] - mean);
    const double sd = std::sqrt(var / n);
    // ~ 16 walkers x 1000 kept steps with tau ~ 50-100: ESS ~ 200, so 10% on the sd.
    EXPECT_NEAR(mean, 0.5, 0.25 * target.sd) << "axis " << i;
    EXPECT_NEAR(sd, target.sd, 0.12 * target.sd) << "axis " << i;
  }
  double c01 = 0;
  for (const auto& x : run.unit) c01 += (x[0] - 0.5) * (x[1] - 0.5);
  EXPECT_NEAR(c01 / n / (target.sd * target.sd), target.rho, 0.1);
  // A d-dimensional Gaussian's E[ln L] is max ln L - d / 2.
  double mean_log_l = 0;
  for (double v : run.log_likelihood) mean_log_l += v;
  EXPECT_NEAR(mean_log_l / n, -dim / 2.0, 0.5);
}

TEST(SamplerEnsemble, TheThreadCountDoesNotChangeTheChain) {
  const CubeGaussian target{4};
  const EnsembleSettings settings{.steps = 50};
  const Starts starts = narrow_starts(target, ensemble_walkers(target.dim, settings), 5);
  const EnsembleRun one = run_stretch_ensemble(target, starts.unit, starts.log_likelihood, settings, 11, 1);
  const EnsembleRun three = run_stretch_ensemble(target, starts.unit, starts.log_likelihood, settings, 11, 3);
  ASSERT_EQ(one.unit.size(), three.unit.size());
  for (std::size_t i = 0; i < one.unit.size(); ++i) {
    ASSERT_EQ(one.unit[i], three.unit[i]) << i;
    ASSERT_EQ(one.log_likelihood[i], three.log_likelihood[i]) << i;
  }
  EXPECT_EQ(one.calls, three.calls);
}

TEST(SamplerEnsemble, RefinesTheNestedPosteriorOfTheTwistedGaussianWidthInLikelihood) {
  // At 50 live points and one slice per parameter the 17-D twisted Gaussian's nested posterior
  // is too narrow: E_post[ln L] 1.8-2.3 nats above the truth (results/bench/sampler-curved.md).
  const TestProblem problem = make_test_problem("twisted-gaussian", 17, 0.9, 0.5);
  Settings settings;
  settings.live_points = 50;
  settings.dlogz = 0.5;
  settings.method = Method::kSlice;
  settings.slices = 17;
  settings.quiet = true;
  const Result plain = run_nested(problem.priors, problem.log_likelihood, settings);
  settings.ensemble.steps = 500;
  const Result refined = run_nested(problem.priors, problem.log_likelihood, settings);
  // The nested part is the same run: same ln Z; the refinement adds its calls.
  EXPECT_EQ(plain.log_z, refined.log_z);
  EXPECT_EQ(refined.calls, plain.calls + refined.ensemble_calls);
  EXPECT_EQ(refined.ensemble_walkers, 34);
  EXPECT_EQ(refined.ensemble_samples.size(), static_cast<std::size_t>(34 * 250));
  const double truth = problem.posterior_mean_log_likelihood;
  EXPECT_GT(plain.posterior_mean_log_likelihood() - truth, 1.0);
  EXPECT_LT(std::abs(refined.posterior_mean_log_likelihood() - truth), 0.5);
  // summarise() reads the ensemble: x3..x17 are N(0, 1) whatever the twist.
  std::vector<std::string> names;
  for (int i = 0; i < 17; ++i) names.push_back("x" + std::to_string(i + 1));
  const auto summary = refined.summarise(names);
  double mean_sd = 0;
  for (int i = 2; i < 17; ++i) mean_sd += summary[static_cast<std::size_t>(i)].sd / 15.0;
  EXPECT_NEAR(mean_sd, 1.0, 0.1);
  EXPECT_GE(refined.max_log_likelihood, plain.max_log_likelihood);
}

}  // namespace
}  // namespace sublens::sampler
