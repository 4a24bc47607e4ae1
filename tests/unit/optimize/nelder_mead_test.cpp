#include "optimize/nelder_mead.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace sublens::optimize {
namespace {

// A correlated 12-D quadratic bowl with its minimum inside the cube: Nelder-Mead must reach
// it from a corner of the bowl to the tolerance, and never leave the cube.
TEST(NelderMead, FindsTheMinimumOfACorrelatedBowlInsideTheCube) {
  const int n = 12;
  std::vector<double> centre(n);
  for (int i = 0; i < n; ++i) centre[i] = 0.3 + 0.03 * i;
  bool left_cube = false;
  auto f = [&](const std::vector<double>& x) {
    double sum = 0, mean = 0;
    for (int i = 0; i < n; ++i) {
      left_cube = left_cube || x[i] < 0.0 || x[i] > 1.0;
      mean += (x[i] - centre[i]) / n;
    }
    for (int i = 0; i < n; ++i) sum += (x[i] - centre[i]) * (x[i] - centre[i]) * (1.0 + i) * 100.0;
    return sum + 5000.0 * mean * mean;
  };
  NelderMeadSettings settings;
  settings.max_calls = 40000;
  settings.f_tolerance = 1e-10;
  const auto result = nelder_mead_unit_cube(f, std::vector<double>(n, 0.6), std::vector<double>(n, 0.05), settings);
  EXPECT_TRUE(result.converged);
  EXPECT_FALSE(left_cube);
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

}  // namespace
}  // namespace sublens::optimize
