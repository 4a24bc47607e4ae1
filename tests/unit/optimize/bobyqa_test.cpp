#include "optimize/bobyqa.hpp"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "support/correlated_bowl.hpp"

#include "optimize/nelder_mead.hpp"

namespace sublens::optimize {
namespace {

// The correlated 12-D bowl of the Nelder-Mead test, minimum inside the cube: BOBYQA must reach
// it, stay in the cube, and need far fewer calls than Nelder-Mead for the same tolerance (the
// reason the grid cells use it).
TEST(Bobyqa, FindsTheMinimumOfACorrelatedBowlInFewerCallsThanNelderMead) {
  testing::CorrelatedBowl bowl;
  const int n = bowl.n;
  const std::vector<double>& centre = bowl.centre;
  auto f = [&](const std::vector<double>& x) { return bowl(x); };
  BobyqaSettings settings;
  settings.max_calls = 40000;
  const auto result = bobyqa_unit_cube(f, std::vector<double>(n, 0.6), std::vector<double>(n, 0.05), settings);
  EXPECT_TRUE(result.converged) << result.stop;
  EXPECT_FALSE(bowl.left_cube);
  EXPECT_LT(result.f, 1e-10);
  for (int i = 0; i < n; ++i) EXPECT_NEAR(result.x[i], centre[i], 1e-5) << i;

  NelderMeadSettings nm;
  nm.max_calls = 40000;
  nm.f_tolerance = 1e-10;
  const auto simplex = nelder_mead_unit_cube(f, std::vector<double>(n, 0.6), std::vector<double>(n, 0.05), nm);
  EXPECT_LT(result.calls * 5, simplex.calls) << result.calls << " against " << simplex.calls;
}

// Rosenbrock's valley in 6-D (minimum 0 at x = 0.75 after the map x = 0.5 + u/4): curved,
// so the quadratic models must be rebuilt as the valley turns.
TEST(Bobyqa, FollowsACurvedValley) {
  const int n = 6;
  auto f = [&](const std::vector<double>& x) {
    double sum = 0;
    for (int i = 0; i + 1 < n; ++i) {
      const double a = 4.0 * (x[i] - 0.5), b = 4.0 * (x[i + 1] - 0.5);
      sum += 100.0 * (b - a * a) * (b - a * a) + (1.0 - a) * (1.0 - a);
    }
    return sum;
  };
  BobyqaSettings settings;
  settings.max_calls = 20000;
  const auto result = bobyqa_unit_cube(f, std::vector<double>(n, 0.3), std::vector<double>(n, 0.05), settings);
  EXPECT_LT(result.f, 1e-8) << result.stop << " after " << result.calls;
  for (int i = 0; i < n; ++i) EXPECT_NEAR(result.x[i], 0.75, 1e-4) << i;
}

// A minimum outside the cube ends on the face at the constrained optimum; rejected points
// (+inf) act as a wall, and the best finite point is returned.
TEST(Bobyqa, RespectsTheFacesAndRejectedPoints) {
  auto f = [](const std::vector<double>& x) {
    if (x[1] > 0.7) return std::numeric_limits<double>::infinity();
    return (x[0] - 1.5) * (x[0] - 1.5) + (x[1] - 0.9) * (x[1] - 0.9);
  };
  BobyqaSettings settings;
  settings.max_calls = 3000;
  const auto result = bobyqa_unit_cube(f, {0.5, 0.2}, {0.1, 0.1}, settings);
  EXPECT_NEAR(result.x[0], 1.0, 1e-6);
  // Pressed against the wall, where the finite minimum lies: (1, 0.7), f = 0.25 + 0.04
  // (measured 0.6999998, 0.2900001: the wall is found by rejections, not by a bound).
  EXPECT_LE(result.x[1], 0.7);
  EXPECT_NEAR(result.x[1], 0.7, 1e-5);
  EXPECT_NEAR(result.f, 0.29, 1e-5);
  EXPECT_LE(result.calls, 3000);
}

}  // namespace
}  // namespace sublens::optimize
