// The Weideman Faddeeva kernel against libcerf (single-threaded oracle: its w_of_z writes
// globals) and against closed forms that need neither.
#include "profiles/faddeeva.hpp"

#include <cerf.h>

#include <cmath>
#include <complex>
#include <vector>

#include <gtest/gtest.h>

#include "support/test_support.hpp"

namespace sublens::profiles {
namespace {

std::complex<double> libcerf_w(double x, double y) { return {re_w_of_z(x, y), im_w_of_z(x, y)}; }

double relative_error(std::complex<double> a, std::complex<double> b) {
  return std::abs(a - b) / std::abs(b);
}

TEST(GaussianFaddeeva, MatchesLibcerfOverTheUpperHalfPlane) {
  // {0} U [1e-8, 1e7] in both coordinates, 201 x 201 log grid.
  std::vector<double> values = {0.0};
  for (int i = 0; i <= 200; ++i) values.push_back(std::pow(10.0, -8.0 + 15.0 * i / 200));
  double worst = 0.0;
  for (double x : values) {
    for (double y : values) worst = testing::worst_of(worst, relative_error(faddeeva({x, y}), libcerf_w(x, y)));
  }
  // Measured 1.2e-14 (libcerf's own accuracy); the brief's bound is 1e-10.
  EXPECT_LT(worst, 5e-14);
}

TEST(GaussianFaddeeva, MatchesLibcerfWhereTheLensingFormulaEvaluatesIt) {
  // z1 = X + iY and z2 = qX + iY/q for the Gaussians and radii the profiles meet:
  // p = q/(s sqrt(2(1-q^2))) with s from 1e-4" to 100", |x'|, |y'| from 1e-3" to 10".
  double worst = 0.0;
  for (double q : {0.05, 0.25, 0.5, 0.8, 0.99, 0.999, 0.99999}) {
    for (double s : {1e-4, 1e-2, 0.3, 3.0, 100.0}) {
      const double p = q / (s * std::sqrt(2.0 * (1.0 - q * q)));
      for (double xp : {0.0, 1e-3, 0.05, 1.0, 10.0}) {
        for (double yp : {0.0, 1e-3, 0.05, 1.0, 10.0}) {
          const double X = p * xp, Y = p * yp;
          worst = testing::worst_of(worst, relative_error(faddeeva({X, Y}), libcerf_w(X, Y)));
          worst = std::max(worst,
                           relative_error(faddeeva({q * X, Y / q}), libcerf_w(q * X, Y / q)));
        }
      }
    }
  }
  EXPECT_LT(worst, 5e-14);
}

TEST(GaussianFaddeeva, LowerHalfPlaneByReflection) {
  double worst = 0.0;
  for (double x : {-3.0, -0.5, 0.0, 0.2, 1.7, 4.0}) {
    for (double y : {-2.5, -1.0, -0.1, -1e-6}) {
      worst = testing::worst_of(worst, relative_error(faddeeva({x, y}), libcerf_w(x, y)));
    }
  }
  EXPECT_LT(worst, 1e-12);
}

TEST(GaussianFaddeeva, ImaginaryAxisIsScaledErfc) {
  // w(iy) = exp(y^2) erfc(y), real: a closed form independent of libcerf.
  for (double y : {0.0, 1e-6, 0.01, 0.3, 1.0, 2.5, 5.0}) {
    const auto w = faddeeva({0.0, y});
    EXPECT_TRUE(testing::IsClose(w.real(), std::exp(y * y) * std::erfc(y), 1e-13)) << y;
    EXPECT_NEAR(w.imag(), 0.0, 1e-16);
  }
  // Real axis: Re w(x) = exp(-x^2).
  for (double x : {0.1, 1.0, 3.0}) {
    // Absolute accuracy only where exp(-x^2) is small against |w| (header comment).
    EXPECT_TRUE(testing::IsClose(faddeeva({x, 0.0}).real(), std::exp(-x * x), 1e-13, 1e-15)) << x;
  }
}

TEST(GaussianFaddeeva, BatchEqualsScalarAcrossBlockBoundaries) {
  const std::size_t n = 131;  // more than two internal blocks, not a multiple of one
  std::vector<double> x(n), y(n), wr(n), wi(n);
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = 0.37 * i - 9.0;
    y[i] = 0.11 * i;
  }
  faddeeva_upper(x.data(), y.data(), n, wr.data(), wi.data());
  for (std::size_t i = 0; i < n; ++i) {
    const auto w = libcerf_w(x[i], y[i]);
    EXPECT_LT(relative_error({wr[i], wi[i]}, w), 5e-14) << i;
  }
}

TEST(GaussianFaddeeva, VectorisableExponential) {
  double worst = 0.0;
  for (double x = -708.0; x <= 0.0; x += 0.01237) {
    worst = testing::worst_of(worst, std::abs(exp_nonpositive(x) - std::exp(x)) / std::exp(x));
  }
  EXPECT_LT(worst, 4e-16);
  EXPECT_EQ(exp_nonpositive(0.0), 1.0);
  EXPECT_EQ(exp_nonpositive(-800.0), 0.0);
  EXPECT_EQ(exp_nonpositive(-INFINITY), 0.0);
}

}  // namespace
}  // namespace sublens::profiles
