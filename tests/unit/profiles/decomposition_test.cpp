// Gaussian decomposition: the Euler inversion against profiles with known answers, the
// least-squares fallback, and the paper's settings.
#include "profiles/gaussian_decomposition.hpp"

#include <cmath>
#include <complex>

#include <gtest/gtest.h>

#include "core/error.hpp"
#include "core/numerics.hpp"
#include "profiles/sersic.hpp"
#include "support/test_support.hpp"

namespace sublens::profiles {
namespace {

// kappa = exp(-R / h): analytic everywhere, so Euler's method applies.
class ExponentialDisk final : public RadialProfile {
 public:
  explicit ExponentialDisk(double h) : h_(h) {}
  double value(double r) const override { return std::exp(-r / h_); }
  std::complex<double> value(std::complex<double> r) const override { return std::exp(-r / h_); }

 private:
  double h_;
};

// An exact sum of two Gaussians whose widths lie on the decomposition's sigma grid.
class TwoGaussians final : public RadialProfile {
 public:
  TwoGaussians(double s1, double s2) : s1_(s1), s2_(s2) {}
  double value(double r) const override {
    return 2.0 * std::exp(-r * r / (2 * s1_ * s1_)) + 0.3 * std::exp(-r * r / (2 * s2_ * s2_));
  }
  std::complex<double> value(std::complex<double> r) const override {
    return 2.0 * std::exp(-r * r / (2 * s1_ * s1_)) + 0.3 * std::exp(-r * r / (2 * s2_ * s2_));
  }

 private:
  double s1_, s2_;
};

TEST(DecompositionSettingsTest, PaperDefaultsComeFromNumerics) {
  const core::Numerics numerics;
  const auto sersic = DecompositionSettings::sersic_family(numerics, 2.0);
  EXPECT_EQ(sersic.gaussians, 30);
  EXPECT_DOUBLE_EQ(sersic.sigma_min, 0.02);
  EXPECT_DOUBLE_EQ(sersic.sigma_max, 100.0);
  EXPECT_EQ(sersic.euler_terms, numerics.decomposition_euler_terms);
  const auto nfw = DecompositionSettings::nfw(numerics, 4.0);
  EXPECT_DOUBLE_EQ(nfw.sigma_min, 0.002);
  EXPECT_DOUBLE_EQ(nfw.sigma_max, 120.0);
}

TEST(DecompositionEuler, ReproducesAnExponentialDisk) {
  DecompositionSettings s;
  s.gaussians = 60;
  s.sigma_min = 1e-4;
  s.sigma_max = 100.0;
  s.euler_terms = 20;
  const ExponentialDisk disk(0.7);
  const auto d = decompose_euler(disk, s);
  EXPECT_EQ(d.method, DecompositionMethod::kEuler);
  ASSERT_EQ(d.sigmas.size(), 60u);
  EXPECT_DOUBLE_EQ(d.sigmas.front(), 1e-4);
  EXPECT_DOUBLE_EQ(d.sigmas.back(), 100.0);
  double worst = 0;
  for (double r = 0.01; r <= 5.0; r *= 1.2) {
    worst = testing::worst_of(worst, std::abs(evaluate(d, r) - disk.value(r)) / disk.value(r));
  }
  EXPECT_LT(worst, 1e-5);
  EXPECT_LT(d.check_error, 5e-5);  // measured 1.8e-5 (at 2 sigma_min)
  // An analytic profile needs no fallback.
  EXPECT_EQ(decompose(disk, s).method, DecompositionMethod::kEuler);
}

TEST(DecompositionLeastSquares, RecoversAnExactGaussianSum) {
  DecompositionSettings s;
  s.gaussians = 21;
  s.sigma_min = 0.01;
  s.sigma_max = 100.0;  // grid: 10^(-2 + k/5)
  const TwoGaussians profile(0.1, 1.0);
  const auto d = decompose_least_squares(profile, s);
  EXPECT_EQ(d.method, DecompositionMethod::kLeastSquares);
  for (double r = 0.01; r <= 5.0; r *= 1.3) {
    EXPECT_TRUE(testing::IsClose(evaluate(d, r), profile.value(r), 1e-7)) << r;
  }
  EXPECT_LT(d.check_error, 1e-6);  // measured 1e-7 (the basis is ill-conditioned)
}

TEST(DecompositionFallback, DetectsTheNearGaussianCoredSersic) {
  // Cored Sersic with n = 0.5, alpha = 2: exp(-b (R^2 + rb^2)/Re^2) is one Gaussian, whose
  // amplitude function is a delta that Euler's inversion cannot represent (the paper's caveat).
  SersicShape shape;
  shape.cored = true;
  shape.intensity = 1.0;
  shape.effective_radius = 0.8;
  shape.sersic_index = 0.5;
  shape.radius_break = 0.05;
  const SersicRadial profile(shape);
  const auto s = DecompositionSettings::sersic_family(core::Numerics{}, 0.8);
  const auto euler = decompose_euler(profile, s);
  EXPECT_GT(euler.check_error, 0.1);  // measured 2.6
  const auto chosen = decompose(profile, s);
  EXPECT_EQ(chosen.method, DecompositionMethod::kLeastSquares);
  EXPECT_LT(chosen.check_error, 2e-2);  // measured 7.7e-3
  EXPECT_DOUBLE_EQ(chosen.euler_check_error, euler.check_error);
  // The check error is the enclosed-mass error: here m(R) = int_0^R kappa(t) t dt by Simpson's
  // rule in t (not the library's table in ln R) against the Gaussians' closed form
  // sum a s^2 (1 - exp(-R^2 / 2 s^2)), at the library's check radii (its table's radii in
  // [check_inner sigma_min, check_outer sigma_max]).
  const double lo = 1e-3 * s.sigma_min, hi = 3.0 * s.sigma_max;
  const int halves = static_cast<int>(std::ceil(0.5 * std::log(hi / lo) * s.table_points_per_efold));
  const double step = std::log(hi / lo) / (2 * halves);
  double independent = 0;
  int radii = 0;
  for (int i = 0; i <= halves; ++i) {
    const double radius = lo * std::exp(2 * step * i);
    if (radius < s.check_inner * s.sigma_min || radius > s.check_outer * s.sigma_max) continue;
    ++radii;
    const int intervals = 4000;
    const double dt = radius / intervals;
    double mass = 0;
    for (int k = 0; k <= intervals; ++k) {
      const double t = k * dt, weight = (k == 0 || k == intervals) ? 1 : (k % 2 ? 4 : 2);
      mass += weight * profile.value(t) * t;
    }
    mass *= dt / 3;
    double gaussians = 0;
    for (std::size_t j = 0; j < chosen.sigmas.size(); ++j) {
      const double s2 = chosen.sigmas[j] * chosen.sigmas[j];
      gaussians += chosen.amplitudes[j] * s2 * -std::expm1(-radius * radius / (2 * s2));
    }
    independent = testing::worst_of(independent, std::abs(gaussians - mass) / mass);
  }
  EXPECT_GT(radii, 100);
  EXPECT_NEAR(independent, chosen.check_error, 1e-6 * chosen.check_error);
}

TEST(DecompositionSettingsTest, InvalidSettingsAreABug) {
  DecompositionSettings s;
  s.sigma_min = 1.0;
  s.sigma_max = 0.5;
  EXPECT_THROW(decompose(ExponentialDisk(1.0), s), core::InternalError);
  s = DecompositionSettings{};
  s.gaussians = 1;
  EXPECT_THROW(decompose(ExponentialDisk(1.0), s), core::InternalError);
}

}  // namespace
}  // namespace sublens::profiles
