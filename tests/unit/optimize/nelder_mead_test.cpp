#include "optimize/nelder_mead.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "support/correlated_bowl.hpp"

namespace sublens::optimize {
namespace {

// A correlated 12-D quadratic bowl with its minimum inside the cube: Nelder-Mead must reach
// it from a corner of the bowl to the tolerance, and never leave the cube.
TEST(NelderMead, FindsTheMinimumOfACorrelatedBowlInsideTheCube) {
  testing::CorrelatedBowl bowl;
  const int n = bowl.n;
  const std::vector<double>& centre = bowl.centre;
  auto f = [&](const std::vector<double>& x) { return bowl(x); };
  NelderMeadSettings settings;
  settings.max_calls = 40000;
  settings.f_tolerance = 1e-10;
  const auto result = nelder_mead_unit_cube(f, std::vector<double>(n, 0.6), std::vector<double>(n, 0.05), settings);
  EXPECT_TRUE(result.converged);
  EXPECT_FALSE(bowl.left_cube);
  EXPECT_LT(result.f, 1e-6);
  for (int i = 0; i < n; ++i) EXPECT_NEAR(result.x[i], centre[i], 1e-3) << i;
}

// A minimum outside the cube: the answer is on the face (clamping), at the constrained optimum.
TEST(NelderMead, StopsAtTheCubeFaceWhenTheMinimumIsOutside) {
  auto f = [](const std::vector<double>& x) { return (x[0] - 1.5) * (x[0] - 1.5) + (x[1] - 0.4) * (x[1] - 0.4); };
  NelderMeadSettings settings;
  settings.max_calls = 5000;
  settings.f_tolerance = 1e-12;
  const auto result = nelder_mead_unit_cube(f, {0.5, 0.5}, {0.1, 0.1}, settings);
  EXPECT_NEAR(result.x[0], 1.0, 1e-5);
  EXPECT_NEAR(result.x[1], 0.4, 1e-4);
  EXPECT_NEAR(result.f, 0.25, 1e-8);
}

// A correlated bowl whose minimum lies 0.005 inside the x0 = 1 face: trial points beyond the
// face are mirrored back, so the simplex keeps its dimension and reaches the minimum (points
// clamped onto the face flattened the simplex there: f = 0.25 at x0 = 1).
TEST(NelderMead, ReachesAMinimumJustInsideAFace) {
  const double c0 = 0.995;
  auto f = [&](const std::vector<double>& x) {
    const double e = (x[1] - 0.5) + 0.8 * (x[0] - c0);
    return 1e4 * ((x[0] - c0) * (x[0] - c0) + e * e);
  };
  NelderMeadSettings settings;
  settings.max_calls = 20000;
  settings.f_tolerance = 1e-6;
  const auto result = nelder_mead_unit_cube(f, {0.4, 0.4}, {0.2, 0.2}, settings);
  EXPECT_LT(result.f, 1e-4);
  EXPECT_NEAR(result.x[0], c0, 1e-4);
  EXPECT_NEAR(result.x[1], 0.5, 1e-4);
}

// A 12-D chained quadratic valley with axis scales over six decades: the first simplex
// "converges" (f spread below the tolerance) at f = 0.0030; restarting from its best vertex
// reaches 0.0013, never worse, and reports the restart.
TEST(NelderMead, RestartsGoFurtherDownAnIllConditionedValley) {
  const int n = 12;
  std::vector<double> centre(n);
  for (int i = 0; i < n; ++i) centre[i] = 0.4 + 0.01 * i;
  auto f = [&](const std::vector<double>& x) {
    double sum = 0;
    for (int i = 0; i < n; ++i) {
      const double e = (x[i] - centre[i]) + (i > 0 ? 0.5 * (x[i - 1] - centre[i - 1]) : 0.0);
      sum += e * e * std::pow(1e6, static_cast<double>(i) / (n - 1)) * 1e4;
    }
    return sum;
  };
  NelderMeadSettings settings;
  settings.max_calls = 100000;
  settings.f_tolerance = 1e-3;
  settings.restart_gain = -1;
  const auto single = nelder_mead_unit_cube(f, std::vector<double>(n, 0.6), std::vector<double>(n, 0.05), settings);
  settings.restart_gain = 0.01;
  const auto restarted = nelder_mead_unit_cube(f, std::vector<double>(n, 0.6), std::vector<double>(n, 0.05), settings);
  EXPECT_EQ(single.restarts, 0);
  EXPECT_TRUE(single.converged);
  EXPECT_GE(restarted.restarts, 1);
  EXPECT_TRUE(restarted.converged);
  EXPECT_LT(restarted.f, 0.6 * single.f);
}

}  // namespace
}  // namespace sublens::optimize
