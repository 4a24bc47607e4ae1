// power_law and sie against independent truth: Keeton 1-D quadrature of kappa, the q = 1
// closed form, the closed-form SIE, finite differences (div alpha = 2 kappa, alpha = grad psi)
// and lenstronomy's EPL numbers (reference/epl.json, conventions converted here).
#include "profiles/power_law.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "io/json.hpp"
#include "profiles/sie.hpp"
#include "support/keeton_quadrature.hpp"
#include "support/test_support.hpp"

namespace sublens::profiles {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct Points {
  std::vector<double> x, y;
};

// The 40 reference points (axes at 0.01"-5" and golden-angle points) of reference/*.json.
Points reference_points() {
  const auto document = io::read_json(testing::shared_reference("epl.json"));
  Points p;
  for (const auto& v : document.root["points"]["x"]) p.x.push_back(v.get<double>());
  for (const auto& v : document.root["points"]["y"]) p.y.push_back(v.get<double>());
  return p;
}

// Points log-spaced in radius 0.01"-5" at varied angles around a centre.
Points ring_points(double cx, double cy, int count = 36) {
  Points p;
  for (int i = 0; i < count; ++i) {
    const double r = 0.01 * std::pow(500.0, i / double(count - 1));
    const double angle = 2.399963229728653 * i;  // golden angle
    p.x.push_back(cx + r * std::cos(angle));
    p.y.push_back(cy + r * std::sin(angle));
  }
  return p;
}

void deflections(const MassProfile& profile, const Points& p, std::vector<double>& ax,
                 std::vector<double>& ay) {
  ax.assign(p.x.size(), 0.0);
  ay.assign(p.x.size(), 0.0);
  profile.add_deflections(p.x.data(), p.y.data(), p.x.size(), ax.data(), ay.data());
}

double point_value(const MassProfile& profile, double x, double y, int what) {
  double ax = 0, ay = 0, k = 0, psi = 0;
  if (what <= 1) profile.add_deflections(&x, &y, 1, &ax, &ay);
  if (what == 2) profile.add_convergence(&x, &y, 1, &k);
  if (what == 3) profile.add_potential(&x, &y, 1, &psi);
  return what == 0 ? ax : what == 1 ? ay : what == 2 ? k : psi;
}

double alpha_component(const MassProfile& profile, double x, double y, int component) {
  double ax = 0, ay = 0;
  profile.add_deflections(&x, &y, 1, &ax, &ay);
  return component == 0 ? ax : ay;
}

// Fourth-order central difference of g along one axis.
template <class G>
double derivative(const G& g, double h) {
  return (-g(2 * h) + 8 * g(h) - 8 * g(-h) + g(-2 * h)) / (12 * h);
}

// Max relative |alpha - oracle| / |oracle| over the points.
double max_oracle_error(const PowerLaw& profile, double theta_e, double slope, double cx,
                        double cy, double q, double phi, const Points& p) {
  const double t = slope - 1.0;
  const double amplitude = (3.0 - slope) / (1.0 + q) * std::pow(theta_e, t);
  auto kappa = [=](double r) { return amplitude * std::pow(r, -t); };
  std::vector<double> ax, ay;
  deflections(profile, p, ax, ay);
  double worst = 0;
  for (std::size_t i = 0; i < p.x.size(); ++i) {
    const auto truth = testing::keeton_deflection(kappa, testing::RadiusConvention::kMajorAxis,
                                                  cx, cy, q, phi, p.x[i], p.y[i]);
    const double err = std::hypot(ax[i] - truth.alpha_x, ay[i] - truth.alpha_y) /
                       std::hypot(truth.alpha_x, truth.alpha_y);
    worst = testing::worst_of(worst, err);
  }
  return worst;
}

TEST(PowerLawOracle, KeetonQuadratureWithinOneInTenBillion) {
  const Points points = ring_points(0.0, 0.0);
  double overall = 0;
  for (double slope : {1.5, 2.0, 2.3, 2.7}) {
    for (double q : {0.25, 0.6, 0.97, 1.0}) {
      const double phi = 37.0;
      const PowerLaw profile(0.0, 0.0, q, phi, 1.2, slope);
      const double worst = max_oracle_error(profile, 1.2, slope, 0.0, 0.0, q, phi, points);
      EXPECT_LT(worst, 1e-12) << "slope " << slope << " q " << q;
      if (!(worst <= overall)) overall = worst;
    }
  }
  std::printf("[ measured ] power_law max |dalpha|/|alpha| vs Keeton quadrature: %.2e\n", overall);
}

TEST(PowerLawOracle, OffsetCentreRotatedAndVerySmallAxisRatio) {
  const double cx = 0.13, cy = -0.21;
  const Points points = ring_points(cx, cy);
  for (double q : {0.1, 0.25}) {
    const PowerLaw profile(cx, cy, q, -63.0, 0.9, 2.15);
    EXPECT_LT(max_oracle_error(profile, 0.9, 2.15, cx, cy, q, -63.0, points), 1e-12) << q;
  }
}

TEST(PowerLawLimits, CircularClosedForm) {
  // q = 1: kappa = (2-t)/2 thetaE^t r^-t, alpha = thetaE^t r^(1-t) along r.
  const Points points = ring_points(0.0, 0.0);
  for (double slope : {1.2, 2.0, 2.6}) {
    const double t = slope - 1.0, theta = 1.3;
    const PowerLaw profile(0.0, 0.0, 1.0, 20.0, theta, slope);
    std::vector<double> ax, ay, kappa(points.x.size(), 0.0);
    deflections(profile, points, ax, ay);
    profile.add_convergence(points.x.data(), points.y.data(), points.x.size(), kappa.data());
    for (std::size_t i = 0; i < points.x.size(); ++i) {
      const double r = std::hypot(points.x[i], points.y[i]);
      const double magnitude = std::pow(theta, t) * std::pow(r, 1.0 - t);
      EXPECT_TRUE(testing::IsClose(ax[i], magnitude * points.x[i] / r, 1e-13, 1e-15));
      EXPECT_TRUE(testing::IsClose(ay[i], magnitude * points.y[i] / r, 1e-13, 1e-15));
      EXPECT_TRUE(testing::IsClose(kappa[i], 0.5 * (2 - t) * std::pow(theta / r, t), 1e-13));
    }
  }
}

TEST(PowerLawLimits, SlopeTwoEqualsClosedFormSie) {
  for (double q : {0.25, 0.7, 0.999, 1.0}) {
    const Points points = ring_points(0.05, 0.02);
    const PowerLaw power_law(0.05, 0.02, q, 110.0, 1.1, 2.0);
    const Sie sie(0.05, 0.02, q, 110.0, 1.1);
    std::vector<double> ax, ay, bx, by;
    deflections(power_law, points, ax, ay);
    deflections(sie, points, bx, by);
    std::vector<double> k1(points.x.size(), 0.0), k2(points.x.size(), 0.0);
    std::vector<double> p1(points.x.size(), 0.0), p2(points.x.size(), 0.0);
    power_law.add_convergence(points.x.data(), points.y.data(), points.x.size(), k1.data());
    sie.add_convergence(points.x.data(), points.y.data(), points.x.size(), k2.data());
    ASSERT_TRUE(power_law.add_potential(points.x.data(), points.y.data(), points.x.size(), p1.data()));
    ASSERT_TRUE(sie.add_potential(points.x.data(), points.y.data(), points.x.size(), p2.data()));
    for (std::size_t i = 0; i < points.x.size(); ++i) {
      const double scale = std::hypot(bx[i], by[i]);
      EXPECT_TRUE(testing::IsClose(ax[i], bx[i], 0, 1e-12 * scale)) << "q " << q << " i " << i;
      EXPECT_TRUE(testing::IsClose(ay[i], by[i], 0, 1e-12 * scale)) << "q " << q << " i " << i;
      EXPECT_TRUE(testing::IsClose(k1[i], k2[i], 1e-13));
      EXPECT_TRUE(testing::IsClose(p1[i], p2[i], 1e-12, 1e-15));
    }
  }
}

TEST(SieLimits, NearlyRoundMatchesTheSphere) {
  // s = sqrt(1 - q^2) -> 0: atan(s x/R)/s must go smoothly to the SIS, alpha = thetaE r/|r|.
  const Sie sphere(0, 0, 1.0, 0, 0.9), nearly(0, 0, 1.0 - 1e-12, 0, 0.9);
  for (double angle : {0.0, 0.7, 1.9, 3.0}) {
    double x = 0.6 * std::cos(angle), y = 0.6 * std::sin(angle);
    double ax = 0, ay = 0, bx = 0, by = 0;
    sphere.add_deflections(&x, &y, 1, &ax, &ay);
    nearly.add_deflections(&x, &y, 1, &bx, &by);
    EXPECT_TRUE(testing::IsClose(ax, 0.9 * std::cos(angle), 1e-15, 1e-16));
    EXPECT_TRUE(testing::IsClose(ay, 0.9 * std::sin(angle), 1e-15, 1e-16));
    EXPECT_TRUE(testing::IsClose(bx, ax, 1e-10, 1e-12));
    EXPECT_TRUE(testing::IsClose(by, ay, 1e-10, 1e-12));
  }
}

TEST(SieOracle, KeetonQuadrature) {
  double overall = 0;
  for (double q : {0.25, 0.5, 0.9}) {
    const Points points = ring_points(-0.1, 0.3);
    const Sie sie(-0.1, 0.3, q, 75.0, 0.85);
    auto kappa = [=](double r) { return 0.85 / ((1.0 + q) * r); };
    std::vector<double> ax, ay;
    deflections(sie, points, ax, ay);
    for (std::size_t i = 0; i < points.x.size(); ++i) {
      const auto truth = testing::keeton_deflection(kappa, testing::RadiusConvention::kMajorAxis,
                                                    -0.1, 0.3, q, 75.0, points.x[i], points.y[i]);
      const double err = std::hypot(ax[i] - truth.alpha_x, ay[i] - truth.alpha_y) /
                         std::hypot(truth.alpha_x, truth.alpha_y);
      overall = testing::worst_of(overall, err);
    }
  }
  EXPECT_LT(overall, 1e-12);
  std::printf("[ measured ] sie max |dalpha|/|alpha| vs Keeton quadrature: %.2e\n", overall);
}

TEST(PowerLawDerivatives, DivergenceIsTwiceKappaAndGradientOfPotentialIsAlpha) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> coordinate(-2.0, 2.0);
  for (double slope : {1.6, 2.0, 2.4}) {
    for (double q : {0.3, 0.8}) {
      const PowerLaw profile(0.1, -0.05, q, 25.0, 1.0, slope);
      const Sie sie(0.1, -0.05, q, 25.0, 1.0);
      for (int trial = 0; trial < 12; ++trial) {
        const double x = coordinate(rng), y = coordinate(rng);
        const double r = std::hypot(x - 0.1, y + 0.05);
        if (r < 0.1) continue;
        const double h = 1e-3 * r;
        for (const MassProfile* p : {static_cast<const MassProfile*>(&profile),
                                     static_cast<const MassProfile*>(&sie)}) {
          if (p == &sie && slope != 2.0) continue;
          const double divergence =
              derivative([&](double d) { return alpha_component(*p, x + d, y, 0); }, h) +
              derivative([&](double d) { return alpha_component(*p, x, y + d, 1); }, h);
          const double kappa = point_value(*p, x, y, 2);
          EXPECT_TRUE(testing::IsClose(divergence, 2 * kappa, 1e-8)) << p->type() << " " << slope;
          const double dpsi_dx = derivative([&](double d) { return point_value(*p, x + d, y, 3); }, h);
          const double dpsi_dy = derivative([&](double d) { return point_value(*p, x, y + d, 3); }, h);
          const double ax = point_value(*p, x, y, 0), ay = point_value(*p, x, y, 1);
          const double scale = std::hypot(ax, ay);
          EXPECT_TRUE(testing::IsClose(dpsi_dx, ax, 0, 1e-8 * scale)) << p->type() << " " << slope;
          EXPECT_TRUE(testing::IsClose(dpsi_dy, ay, 0, 1e-8 * scale)) << p->type() << " " << slope;
        }
      }
    }
  }
}

TEST(PowerLawReference, MatchesLenstronomyEplAfterConvertingConventions) {
  const auto document = io::read_json(testing::shared_reference("epl.json"));
  const Points points = reference_points();
  double worst_alpha = 0, worst_kappa = 0, worst_psi = 0;
  int cases = 0;
  ASSERT_EQ(points.x.size(), 40u);
  for (const auto& c : document.root["cases"]) {
    ++cases;
    const auto& kw = c["kwargs"];
    const double theta_l = kw["theta_E"].get<double>(), gamma = kw["gamma"].get<double>();
    const double e1 = kw["e1"].get<double>(), e2 = kw["e2"].get<double>();
    const double cx = kw["center_x"].get<double>(), cy = kw["center_y"].get<double>();
    // lenstronomy: phi = atan2(e2, e1)/2 (radians), q = (1-|e|)/(1+|e|), circularised radius
    // with kappa = (3-gamma)/2 (thetaE_L/R_circ)^t. Ours: major-axis radius and (1+q), so
    // thetaE = thetaE_L ((1+q)/2)^(1/t) / sqrt(q).
    const double e = std::hypot(e1, e2);
    const double q = (1 - e) / (1 + e);
    const double phi = 0.5 * std::atan2(e2, e1) * 180.0 / kPi;
    const double t = gamma - 1;
    const double theta = theta_l * std::pow(0.5 * (1 + q), 1 / t) / std::sqrt(q);
    const PowerLaw profile(cx, cy, q, phi, theta, gamma);
    std::vector<double> ax, ay, kappa(points.x.size(), 0.0), psi(points.x.size(), 0.0);
    deflections(profile, points, ax, ay);
    profile.add_convergence(points.x.data(), points.y.data(), points.x.size(), kappa.data());
    profile.add_potential(points.x.data(), points.y.data(), points.x.size(), psi.data());
    const auto& ref = c["lenstronomy"];
    for (std::size_t i = 0; i < points.x.size(); ++i) {
      const double rx = ref["alpha_x"][i].get<double>(), ry = ref["alpha_y"][i].get<double>();
      const double err = std::hypot(ax[i] - rx, ay[i] - ry) / std::hypot(rx, ry);
      worst_alpha = testing::worst_of(worst_alpha, err);
      const double rk = ref["kappa"][i].get<double>();
      worst_kappa = testing::worst_of(worst_kappa, std::abs(kappa[i] - rk) / rk);
      const double rp = ref["potential"][i].get<double>();
      worst_psi = testing::worst_of(worst_psi, std::abs(psi[i] - rp) / std::max(std::abs(rp), 1e-3));
    }
  }
  EXPECT_EQ(cases, 12);  // every case of the reference file was compared
  EXPECT_LT(worst_alpha, 1e-10);
  EXPECT_LT(worst_kappa, 1e-10);
  EXPECT_LT(worst_psi, 1e-10);
  std::printf("[ measured ] power_law vs lenstronomy EPL: alpha %.2e kappa %.2e psi %.2e\n",
              worst_alpha, worst_kappa, worst_psi);
}

TEST(PowerLawSeries, TermCountFollowsAxisRatioAndMeetsTolerance) {
  const PowerLaw round(0, 0, 0.9, 0, 1, 2.1), flat(0, 0, 0.25, 0, 1, 2.1);
  EXPECT_LT(round.series_terms(), flat.series_terms());
  // f = 0.6 at q = 0.25: f^N/(1-f) <= 1e-15 needs N >= 70.
  EXPECT_GE(flat.series_terms(), 70);
  EXPECT_EQ(PowerLaw(0, 0, 1.0, 0, 1, 2.1).series_terms(), 1);
}

TEST(PowerLawEdges, CentreIsFiniteAndPointMassSlopeHasNoPotential) {
  const PowerLaw profile(0.2, 0.1, 0.5, 10, 1.0, 2.5);
  double x = 0.2, y = 0.1, ax = 0, ay = 0, k = 0;
  profile.add_deflections(&x, &y, 1, &ax, &ay);
  profile.add_convergence(&x, &y, 1, &k);
  EXPECT_TRUE(std::isfinite(ax) && std::isfinite(ay) && std::isfinite(k));
  const PowerLaw point_mass(0, 0, 0.7, 0, 1.0, 3.0);
  double psi = 0, px = 1.0, py = 0.5;
  EXPECT_FALSE(point_mass.add_potential(&px, &py, 1, &psi));
  // No mass at all when thetaE = 0, for every slope (including the gamma = 1 sheet).
  const PowerLaw empty(0, 0, 0.7, 0, 0.0, 1.0);
  double ex = 0, ey = 0, ek = 0;
  empty.add_deflections(&px, &py, 1, &ex, &ey);
  empty.add_convergence(&px, &py, 1, &ek);
  EXPECT_EQ(ex, 0.0);
  EXPECT_EQ(ey, 0.0);
  EXPECT_EQ(ek, 0.0);
}

TEST(PowerLawMath, VectorisedLogAndExpAgreeWithLibm) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> exponent(-300.0, 300.0);
  double worst_log = 0, worst_exp = 0;
  for (int i = 0; i < 20000; ++i) {
    const double x = std::pow(10.0, exponent(rng) / 10.0) * (1.0 + 1e-3 * i / 20000.0);
    worst_log = testing::worst_of(worst_log, std::abs(detail::vlog(x) - std::log(x)) /
                                        std::max(std::abs(std::log(x)), 1e-300));
    const double y = exponent(rng) * 2.0;
    worst_exp = testing::worst_of(worst_exp, std::abs(detail::vexp(y) - std::exp(y)) / std::exp(y));
  }
  EXPECT_LT(worst_log, 4e-16);
  EXPECT_LT(worst_exp, 4e-16);
  EXPECT_EQ(detail::vlog(1.0), 0.0);
  EXPECT_EQ(detail::vexp(0.0), 1.0);
}

}  // namespace
}  // namespace sublens::profiles
