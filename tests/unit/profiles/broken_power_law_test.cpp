// broken_power_law against independent truth: Keeton 1-D quadrature of its kappa (with the
// break as a split point), O'Riordan's normalisation (mean kappa 1 inside the Einstein
// ellipse, integrated here), t1 = t2 = power_law, break_radius 0, continuity through t2 = 2,
// and div alpha = 2 kappa by finite differences.
#include "profiles/broken_power_law.hpp"

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "core/error.hpp"

#include "profiles/power_law.hpp"
#include "support/keeton_quadrature.hpp"
#include "support/test_support.hpp"

namespace sublens::profiles {
namespace {

struct Points {
  std::vector<double> x, y;
};

Points ring_points(double cx, double cy, int count = 40) {
  Points p;
  for (int i = 0; i < count; ++i) {
    const double r = 0.01 * std::pow(500.0, i / double(count - 1));
    const double angle = 2.399963229728653 * i;
    p.x.push_back(cx + r * std::cos(angle));
    p.y.push_back(cy + r * std::sin(angle));
  }
  // The axes, where |v| = f exactly (the slowest rays of the series).
  for (double r : {0.01, 0.2, 1.0, 4.0}) {
    for (double a : {0.0, 0.5 * 3.14159265358979, 3.14159265358979, -0.5 * 3.14159265358979}) {
      p.x.push_back(cx + r * std::cos(a));
      p.y.push_back(cy + r * std::sin(a));
    }
  }
  return p;
}

struct Case {
  double q, phi, theta_e, t1, t2, rb;
};

// kB of O'Riordan eq. 5 written directly from the definition "mean kappa inside the ellipse
// R <= b is 1" (b = sqrt(q) thetaE), for the test's independent kappa.
double kappa_break_from_mass(const Case& c) {
  const double b = std::sqrt(c.q) * c.theta_e;
  // mean kappa inside R <= b for kB = 1: (2/b^2) int_0^b kappa(R) R dR.
  double integral;
  if (c.rb >= b) {
    integral = std::pow(c.rb, c.t1) * std::pow(b, 2 - c.t1) / (2 - c.t1);
  } else {
    const double inner = c.rb * c.rb / (2 - c.t1);
    // rb^t2 (b^eps - rb^eps)/eps = rb^2 expm1(eps ln(b/rb))/eps, eps = 2 - t2 (-> ln at 0).
    const double eps = 2 - c.t2, log_ratio = std::log(b / c.rb);
    const double outer = c.rb * c.rb * (eps == 0 ? log_ratio : std::expm1(eps * log_ratio) / eps);
    integral = inner + outer;
  }
  return 1.0 / (2.0 / (b * b) * integral);
}

double max_oracle_error(const Case& c, double cx, double cy, const Points& p) {
  const BrokenPowerLaw profile(cx, cy, c.q, c.phi, c.theta_e, c.t1, c.t2, c.rb);
  const double kb = kappa_break_from_mass(c);
  auto kappa = [&](double r) {
    return kb * std::pow(c.rb / r, r <= c.rb ? c.t1 : c.t2);
  };
  std::vector<double> ax(p.x.size(), 0.0), ay(p.x.size(), 0.0);
  profile.add_deflections(p.x.data(), p.y.data(), p.x.size(), ax.data(), ay.data());
  double worst = 0;
  for (std::size_t i = 0; i < p.x.size(); ++i) {
    const auto truth =
        testing::keeton_deflection(kappa, testing::RadiusConvention::kMinorAxis, cx, cy, c.q,
                                   c.phi, p.x[i], p.y[i], {c.rb});
    const double err = std::hypot(ax[i] - truth.alpha_x, ay[i] - truth.alpha_y) /
                       std::hypot(truth.alpha_x, truth.alpha_y);
    worst = testing::worst_of(worst, err);
  }
  return worst;
}

TEST(BrokenPowerLawOracle, KeetonQuadratureWithinOneInTenBillion) {
  const Points points = ring_points(0.0, 0.0);
  const Case cases[] = {
      {0.25, 30.0, 0.9, 0.3, 1.1, 0.2},   // the paper's regime at the flattest q
      {0.2, -15.0, 1.0, 0.5, 1.3, 0.1},   // q < 1/3: the plain series diverges here
      {0.6, 100.0, 0.85, 0.0, 0.9, 0.4},  // flat core (t1 = 0)
      {0.8, 45.0, 1.2, 1.2, 1.8, 0.05},
      {0.95, 0.0, 0.8, 0.4, 2.5, 0.3},    // steep outer slope, t2 > 2
      {0.5, 60.0, 0.7, 0.6, 1.4, 1.5},    // break outside the Einstein radius (nu > 1)
      {1.0, 0.0, 1.0, 0.5, 1.2, 0.3},     // circular
  };
  double overall = 0;
  for (const Case& c : cases) {
    const double worst = max_oracle_error(c, 0.0, 0.0, points);
    EXPECT_LT(worst, 1e-12) << "q " << c.q << " t1 " << c.t1 << " t2 " << c.t2 << " rb " << c.rb;
    std::printf("[ measured ]   q %.2f t1 %.1f t2 %.1f rb %.2f: %.2e\n", c.q, c.t1, c.t2, c.rb,
                worst);
    if (!(worst <= overall)) overall = worst;
  }
  std::printf("[ measured ] broken_power_law max |dalpha|/|alpha| vs Keeton quadrature: %.2e\n",
              overall);
}

TEST(BrokenPowerLawOracle, OffsetCentreAndOuterSlopeTwo) {
  const Points points = ring_points(-0.2, 0.15);
  double overall = 0;
  for (double t2 : {2.0, 2.0 - 1e-9, 2.0 + 1e-6, 1.999}) {
    const Case c{0.4, -40.0, 1.0, 0.4, t2, 0.25};
    const double worst = max_oracle_error(c, -0.2, 0.15, points);
    EXPECT_LT(worst, 1e-12) << "t2 " << t2;
    if (!(worst <= overall)) overall = worst;
  }
  std::printf("[ measured ] broken_power_law near t2 = 2 vs Keeton quadrature: %.2e\n", overall);
}

TEST(BrokenPowerLawNormalisation, MeanKappaInsideEinsteinEllipseIsOne) {
  for (const Case& c : {Case{0.5, 20, 1.1, 0.3, 1.2, 0.3}, Case{0.8, 0, 0.9, 0.5, 2.0, 0.2},
                        Case{0.7, 0, 0.5, 0.8, 1.5, 0.9}}) {
    const BrokenPowerLaw profile(0, 0, c.q, 0.0, c.theta_e, c.t1, c.t2, c.rb);
    // Homoeoidal: mean kappa inside R <= b is (2/b^2) int_0^b kappa(R) R dR along the minor
    // axis (x' = 0, so R = |y'|); integrate the profile's own kappa with tanh-sinh, split at rb.
    const double b = std::sqrt(c.q) * c.theta_e;
    auto integrand = [&](double r, double, double) {
      double x = 0.0, y = r, k = 0.0;
      profile.add_convergence(&x, &y, 1, &k);
      return k * r;
    };
    // Below r0 the profile moves points out to its radial minimum (1e-8"), so that sliver is
    // added analytically from kappa(r0) and the inner slope.
    const double r0 = 1e-5;
    const double kappa_r0 = integrand(r0, 0, 0) / r0;
    double integral = kappa_r0 * r0 * r0 / (2 - c.t1);
    if (c.rb < b) {
      integral += testing::tanh_sinh(integrand, r0, c.rb) + testing::tanh_sinh(integrand, c.rb, b);
    } else {
      integral += testing::tanh_sinh(integrand, r0, b);
    }
    EXPECT_TRUE(testing::IsClose(2.0 / (b * b) * integral, 1.0, 1e-12))
        << "q " << c.q << " t1 " << c.t1 << " t2 " << c.t2 << " rb " << c.rb;
  }
}

TEST(BrokenPowerLawLimits, EqualSlopesArePowerLaw) {
  // t1 = t2 = t is kappa = (2-t)/2 (b/R)^t, b = sqrt(q) thetaE_BPL; power_law has
  // b^t = 2 (q thetaE_PL)^t/(1+q), so thetaE_PL = sqrt(q) thetaE ((1+q)/2)^(1/t) / q.
  const Points points = ring_points(0.1, 0.0);
  for (double q : {0.25, 0.7, 1.0}) {
    for (double t : {0.6, 1.0, 1.4}) {
      for (double rb : {0.05, 0.5, 3.0}) {
        const double theta = 1.05;
        const BrokenPowerLaw broken(0.1, 0.0, q, 33.0, theta, t, t, rb);
        const double theta_pl = std::sqrt(q) * theta * std::pow(0.5 * (1 + q), 1 / t) / q;
        const PowerLaw power_law(0.1, 0.0, q, 33.0, theta_pl, t + 1.0);
        std::vector<double> ax(points.x.size(), 0.0), ay(points.x.size(), 0.0);
        std::vector<double> bx(points.x.size(), 0.0), by(points.x.size(), 0.0);
        std::vector<double> k1(points.x.size(), 0.0), k2(points.x.size(), 0.0);
        broken.add_deflections(points.x.data(), points.y.data(), points.x.size(), ax.data(), ay.data());
        power_law.add_deflections(points.x.data(), points.y.data(), points.x.size(), bx.data(), by.data());
        broken.add_convergence(points.x.data(), points.y.data(), points.x.size(), k1.data());
        power_law.add_convergence(points.x.data(), points.y.data(), points.x.size(), k2.data());
        for (std::size_t i = 0; i < points.x.size(); ++i) {
          const double scale = std::hypot(bx[i], by[i]);
          EXPECT_TRUE(testing::IsClose(ax[i], bx[i], 0, 1e-12 * scale)) << q << " " << t << " " << rb;
          EXPECT_TRUE(testing::IsClose(ay[i], by[i], 0, 1e-12 * scale)) << q << " " << t << " " << rb;
          EXPECT_TRUE(testing::IsClose(k1[i], k2[i], 1e-12));
        }
      }
    }
  }
}

TEST(BrokenPowerLawLimits, ZeroBreakRadiusIsOuterPowerLawAndSmallBreakApproachesIt) {
  const Points points = ring_points(0.0, 0.0);
  const double q = 0.6, theta = 1.0, t2 = 1.2;
  const BrokenPowerLaw zero(0, 0, q, 10.0, theta, 0.3, t2, 0.0);
  const BrokenPowerLaw tiny(0, 0, q, 10.0, theta, 0.3, t2, 1e-7);
  std::vector<double> ax(points.x.size(), 0.0), ay(points.x.size(), 0.0);
  std::vector<double> bx(points.x.size(), 0.0), by(points.x.size(), 0.0);
  zero.add_deflections(points.x.data(), points.y.data(), points.x.size(), ax.data(), ay.data());
  tiny.add_deflections(points.x.data(), points.y.data(), points.x.size(), bx.data(), by.data());
  for (std::size_t i = 0; i < points.x.size(); ++i) {
    // The difference is the mass deficit inside rb: relative ~ (rb/R)^(2-t2) <= 1e-3 here.
    const double scale = std::hypot(ax[i], ay[i]);
    EXPECT_TRUE(testing::IsClose(bx[i], ax[i], 0, 2e-3 * scale));
    EXPECT_TRUE(testing::IsClose(by[i], ay[i], 0, 2e-3 * scale));
  }
  auto kappa = [&](double r) { return 0.5 * (2 - t2) * std::pow(std::sqrt(q) * theta / r, t2); };
  for (std::size_t i = 0; i < points.x.size(); ++i) {
    const auto truth = testing::keeton_deflection(kappa, testing::RadiusConvention::kMinorAxis, 0,
                                                  0, q, 10.0, points.x[i], points.y[i]);
    EXPECT_TRUE(testing::IsClose(ax[i], truth.alpha_x, 0, 1e-10 * std::hypot(ax[i], ay[i])));
    EXPECT_TRUE(testing::IsClose(ay[i], truth.alpha_y, 0, 1e-10 * std::hypot(ax[i], ay[i])));
  }
}

TEST(BrokenPowerLawLimits, CircularClosedFormAndNearlyRound) {
  // q = 1: alpha(r) = (2/r) int_0^r kappa rho drho along r, with kB from the mass definition.
  const Case c{1.0, 0.0, 1.1, 0.4, 1.3, 0.35};
  const double kb = kappa_break_from_mass(c);
  const BrokenPowerLaw round(0, 0, 1.0, 0.0, c.theta_e, c.t1, c.t2, c.rb);
  const BrokenPowerLaw nearly(0, 0, 1.0 - 1e-9, 0.0, c.theta_e, c.t1, c.t2, c.rb);
  for (double r : {0.01, 0.2, 0.35, 0.5, 1.0, 4.0}) {
    const double mass = r <= c.rb
                            ? kb * std::pow(c.rb, c.t1) * std::pow(r, 2 - c.t1) / (2 - c.t1)
                            : kb * c.rb * c.rb / (2 - c.t1) +
                                  kb * std::pow(c.rb, c.t2) *
                                      (std::pow(r, 2 - c.t2) - std::pow(c.rb, 2 - c.t2)) /
                                      (2 - c.t2);
    const double magnitude = 2 * mass / r;
    double x = r * std::cos(1.1), y = r * std::sin(1.1);
    double ax = 0, ay = 0, bx = 0, by = 0;
    round.add_deflections(&x, &y, 1, &ax, &ay);
    nearly.add_deflections(&x, &y, 1, &bx, &by);
    EXPECT_TRUE(testing::IsClose(ax, magnitude * x / r, 1e-13)) << r;
    EXPECT_TRUE(testing::IsClose(ay, magnitude * y / r, 1e-13)) << r;
    EXPECT_TRUE(testing::IsClose(bx, ax, 1e-8)) << r;
    EXPECT_TRUE(testing::IsClose(by, ay, 1e-8)) << r;
  }
}

TEST(BrokenPowerLawDerivatives, DivergenceIsTwiceKappa) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> coordinate(-1.5, 1.5);
  const BrokenPowerLaw profile(0.05, 0.05, 0.45, 70.0, 1.0, 0.4, 1.3, 0.3);
  auto alpha = [&](double x, double y, int component) {
    double ax = 0, ay = 0;
    profile.add_deflections(&x, &y, 1, &ax, &ay);
    return component == 0 ? ax : ay;
  };
  int checked = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const double x = coordinate(rng), y = coordinate(rng);
    double xp, yp;
    profile.frame().to_frame(x, y, xp, yp);
    const double big_r = std::hypot(0.45 * xp, yp);
    const double h = 1e-3 * std::hypot(xp, yp);
    if (std::abs(big_r - 0.3) < 10 * h || big_r < 0.02) continue;  // stencil must not cross the kink
    auto d = [&](auto g) { return (-g(2 * h) + 8 * g(h) - 8 * g(-h) + g(-2 * h)) / (12 * h); };
    const double divergence = d([&](double e) { return alpha(x + e, y, 0); }) +
                              d([&](double e) { return alpha(x, y + e, 1); });
    double k = 0, px = x, py = y;
    profile.add_convergence(&px, &py, 1, &k);
    EXPECT_TRUE(testing::IsClose(divergence, 2 * k, 1e-8)) << x << " " << y;
    // Curl-free: d alpha_x/dy = d alpha_y/dx.
    const double dxy = d([&](double e) { return alpha(x, y + e, 0); });
    const double dyx = d([&](double e) { return alpha(x + e, y, 1); });
    EXPECT_TRUE(testing::IsClose(dxy, dyx, 0, 1e-8 * std::max(1.0, k)));
    ++checked;
  }
  EXPECT_GT(checked, 20);
}

TEST(BrokenPowerLawSeries, TermCountBoundedLikeTessoreMetcalf) {
  // |v| <= f = (1-q)/(1+q): at q = 0.25, f^N/(1-f) <= 1e-15 needs ~70 terms, not the
  // thousands the plain series in u would need (it diverges for q < 1/3).
  const BrokenPowerLaw flat(0, 0, 0.25, 0, 1, 0.5, 1.2, 0.2);
  EXPECT_GE(flat.series_terms(), 65);
  EXPECT_LE(flat.series_terms(), 90);
  const BrokenPowerLaw round(0, 0, 0.9, 0, 1, 0.5, 1.2, 0.2);
  EXPECT_LT(round.series_terms(), 25);
}

TEST(BrokenPowerLawEdges, BadParametersAreDataErrorsAndCentreIsFinite) {
  EXPECT_THROW(BrokenPowerLaw(0, 0, 0.0, 0, 1, 0.5, 1.2, 0.2), core::DataError);
  EXPECT_THROW(BrokenPowerLaw(0, 0, 1.2, 0, 1, 0.5, 1.2, 0.2), core::DataError);
  EXPECT_THROW(BrokenPowerLaw(0, 0, 0.5, 0, 1, 2.5, 1.2, 0.2), core::DataError);
  EXPECT_THROW(BrokenPowerLaw(0, 0, 0.5, 0, 1, 0.5, 1.2, -0.1), core::DataError);
  EXPECT_THROW(BrokenPowerLaw(0, 0, 0.5, 0, 1, 0.5, 2.0, 0.0), core::DataError);
  const BrokenPowerLaw profile(0.3, 0.3, 0.5, 0, 1, 0.5, 1.2, 0.2);
  double x = 0.3, y = 0.3, ax = 0, ay = 0, k = 0;
  profile.add_deflections(&x, &y, 1, &ax, &ay);
  profile.add_convergence(&x, &y, 1, &k);
  EXPECT_TRUE(std::isfinite(ax) && std::isfinite(ay) && std::isfinite(k));
  double psi = 0;
  EXPECT_FALSE(profile.add_potential(&x, &y, 1, &psi));
}

}  // namespace
}  // namespace sublens::profiles
