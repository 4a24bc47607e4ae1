// Natural cubic spline on a uniform grid: exact for straight lines, O(h^4) inside for smooth
// functions, and it interpolates the knots.
#include <cmath>
#include <vector>

#include "cosmology/uniform_spline.hpp"
#include "support/test_support.hpp"

namespace sublens::cosmology {
namespace {

using sublens::testing::IsClose;

UniformCubicSpline tabulate(double (*f)(double), double x0, double step, int n) {
  std::vector<double> values(n);
  for (int i = 0; i < n; ++i) values[i] = f(x0 + i * step);
  return UniformCubicSpline(x0, step, std::move(values));
}

TEST(CosmologyUniformSpline, ReproducesLinesAndKnots) {
  const auto line = tabulate([](double x) { return 3.0 * x - 2.0; }, -1.0, 0.25, 9);
  for (double x = -1.0; x <= 1.0; x += 0.0371) EXPECT_TRUE(IsClose(line(x), 3.0 * x - 2.0, 1e-14, 1e-14)) << x;
  const auto wave = tabulate([](double x) { return std::sin(x); }, 0.0, 0.3, 20);
  for (int i = 0; i < 20; ++i) EXPECT_TRUE(IsClose(wave(0.3 * i), std::sin(0.3 * i), 1e-14, 1e-15)) << i;
}

TEST(CosmologyUniformSpline, FourthOrderInside) {
  // Halving h away from the ends should cut the error ~16x.
  auto worst_error = [](double step) {
    const int n = static_cast<int>(std::lround(6.0 / step)) + 1;
    const auto spline = tabulate([](double x) { return std::exp(0.5 * x) * std::cos(x); }, -3.0, step, n);
    double worst = 0.0;
    for (double x = -1.0; x <= 1.0; x += 0.001) {
      worst = testing::worst_of(worst, std::abs(spline(x) - std::exp(0.5 * x) * std::cos(x)));
    }
    return worst;
  };
  const double coarse = worst_error(0.1), fine = worst_error(0.05);
  EXPECT_LT(coarse, 1e-5);
  EXPECT_GT(coarse / fine, 10.0);
  EXPECT_LT(coarse / fine, 25.0);
}

}  // namespace
}  // namespace sublens::cosmology
