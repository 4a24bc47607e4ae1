// The elliptical Gaussian and mge against lenstronomy's reference file (conventions converted
// here), the Keeton quadrature, the circular closed form, and finite differences.
#include "profiles/gaussian.hpp"

#include <cmath>
#include <fstream>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "io/json.hpp"
#include "profiles/gaussian_oracle.hpp"
#include "profiles/mge.hpp"
#include "profiles/registry.hpp"
#include "support/test_support.hpp"

namespace sublens::profiles {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct Vec2 {
  double x, y;
};

Vec2 deflection(const MassProfile& p, double x, double y) {
  double ax = 0, ay = 0;
  p.add_deflections(&x, &y, 1, &ax, &ay);
  return {ax, ay};
}
double convergence(const MassProfile& p, double x, double y) {
  double k = 0;
  p.add_convergence(&x, &y, 1, &k);
  return k;
}

TEST(GaussianReference, LenstronomyCasesAndTheirQuadrature) {
  std::ifstream file(testing::shared_reference("gaussian_ellipse_kappa.json"));
  ASSERT_TRUE(file) << "missing reference file";
  const auto ref = nlohmann::json::parse(file);
  const auto xs = ref["points"]["x"].get<std::vector<double>>();
  const auto ys = ref["points"]["y"].get<std::vector<double>>();
  int cases = 0;
  for (const auto& c : ref["cases"]) {
    // lenstronomy: amp = total mass, sigma circularised, phi radians from (e1, e2) = f(cos, sin).
    const auto& k = c["kwargs"];
    const double amp = k["amp"], sigma = k["sigma"];
    const double e1 = k["e1"], e2 = k["e2"];
    const double f = std::hypot(e1, e2);
    const double q = (1.0 - f) / (1.0 + f);
    const double phi_degrees = 0.5 * std::atan2(e2, e1) * 180.0 / kPi;
    const double kappa0 = amp / (2.0 * kPi * sigma * sigma);
    const GaussianMass g(k["center_x"], k["center_y"], q, phi_degrees, kappa0, sigma);
    double scale = 0;
    for (std::size_t i = 0; i < xs.size(); ++i) {
      scale = std::max(scale, std::hypot(double(c["quadrature_reference"]["alpha_x"][i]),
                                         double(c["quadrature_reference"]["alpha_y"][i])));
    }
    for (std::size_t i = 0; i < xs.size(); ++i) {
      const Vec2 a = deflection(g, xs[i], ys[i]);
      const double qx = c["quadrature_reference"]["alpha_x"][i];
      const double qy = c["quadrature_reference"]["alpha_y"][i];
      // Relative to |alpha| at the point (the reference's own measure); the quadrature itself
      // agrees with lenstronomy to 1.7e-12 at q = 0.999.
      const double tolerance = 5e-12 * std::hypot(qx, qy) + 1e-16 * scale;
      EXPECT_LE(std::hypot(a.x - qx, a.y - qy), tolerance) << "q " << q << " point " << i;
      const double lx = c["lenstronomy"]["alpha_x"][i], ly = c["lenstronomy"]["alpha_y"][i];
      EXPECT_LE(std::hypot(a.x - lx, a.y - ly), 5e-12 * std::hypot(lx, ly) + 1e-16 * scale);
      // lenstronomy's kappa comes from its Hessian: absolute accuracy only.
      EXPECT_NEAR(convergence(g, xs[i], ys[i]), double(c["lenstronomy"]["kappa"][i]),
                  2e-12 * kappa0);
    }
    ++cases;
  }
  EXPECT_EQ(cases, 7);
}

TEST(GaussianOracle, KeetonQuadratureDownToQuarterAxisRatio) {
  for (double q : {0.25, 0.5, 0.9, 0.999, 1.0 - 1e-6, 1.0 - 1e-9, 1.0 - 1e-13}) {
    const double kappa0 = 0.9, sigma = 0.7, phi = 33.0, cx = 0.05, cy = -0.1;
    const GaussianMass g(cx, cy, q, phi, kappa0, sigma);
    // Circularised profile: kappa(xi) = kappa_R(sqrt(q) xi).
    auto kappa_xi = [&](double xi) {
      return kappa0 * std::exp(-q * xi * xi / (2.0 * sigma * sigma));
    };
    double worst = 0;
    for (const auto& [px, py] : testing::oracle_points()) {
      const double x = cx + px, y = cy + py;
      const auto [ox, oy] = testing::keeton_deflection(kappa_xi, cx, cy, q, phi, x, y);
      const Vec2 a = deflection(g, x, y);
      worst = testing::worst_of(worst, std::hypot(a.x - ox, a.y - oy) / std::hypot(ox, oy));
    }
    // Target 1e-10 (analytic profiles over 0.01"-5").
    EXPECT_LT(worst, 1e-11) << "q " << q;
  }
}

TEST(GaussianLimit, NearlyCircularApproachesTheCircularClosedForm) {
  const double kappa0 = 1.2, sigma = 0.5, phi = 70.0;
  const GaussianMass circular(0, 0, 1.0, phi, kappa0, sigma);
  for (const auto& [x, y] : testing::oracle_points()) {
    // Closed form: alpha = 2 sigma^2 kappa0 (1 - exp(-r^2/2sigma^2))/r^2 (x, y).
    const double r2 = x * x + y * y;
    const double factor = 2.0 * sigma * sigma * kappa0 * (-std::expm1(-r2 / (2 * sigma * sigma))) / r2;
    const Vec2 a = deflection(circular, x, y);
    EXPECT_TRUE(testing::IsClose(a.x, factor * x, 1e-14, 1e-17));
    EXPECT_TRUE(testing::IsClose(a.y, factor * y, 1e-14, 1e-17));
  }
  // The elliptical formula converges to it linearly in 1 - q.
  double previous = HUGE_VAL;
  for (double eps : {1e-2, 1e-3, 1e-4, 1e-5}) {
    const GaussianMass g(0, 0, 1.0 - eps, phi, kappa0, sigma);
    double worst = 0;
    for (const auto& [x, y] : testing::oracle_points()) {
      const Vec2 a = deflection(g, x, y), b = deflection(circular, x, y);
      worst = testing::worst_of(worst, std::hypot(a.x - b.x, a.y - b.y) / std::hypot(b.x, b.y));
    }
    EXPECT_LT(worst, 2.0 * eps) << eps;
    EXPECT_LT(worst, 0.2 * previous) << eps;
    previous = worst;
  }
}

// Fourth-order central differences.
template <typename F>
double derivative(F f, double at, double h) {
  return (-f(at + 2 * h) + 8 * f(at + h) - 8 * f(at - h) + f(at - 2 * h)) / (12 * h);
}

TEST(GaussianDerivatives, DivergenceIsTwiceKappaAndCurlVanishes) {
  for (double q : {0.25, 0.6, 1.0}) {
    const GaussianMass g(0.1, 0.2, q, -25.0, 0.8, 0.6);
    for (const auto& [px, py] : testing::oracle_points(12)) {
      const double x = 0.1 + px, y = 0.2 + py;
      const double h = 1e-3 * std::max(0.05, std::hypot(px, py));
      const double dax_dx = derivative([&](double t) { return deflection(g, t, y).x; }, x, h);
      const double day_dy = derivative([&](double t) { return deflection(g, x, t).y; }, y, h);
      const double dax_dy = derivative([&](double t) { return deflection(g, x, t).x; }, y, h);
      const double day_dx = derivative([&](double t) { return deflection(g, t, y).y; }, x, h);
      EXPECT_NEAR(dax_dx + day_dy, 2.0 * convergence(g, x, y), 1e-8) << q << " " << px;
      EXPECT_NEAR(dax_dy, day_dx, 1e-8) << q << " " << px;  // alpha is a gradient
    }
  }
}

TEST(GaussianDerivatives, CircularPotentialIsTheDeflectionPotential) {
  const GaussianMass g(0.3, -0.2, 1.0, 0.0, 0.7, 0.4);
  auto psi = [&](double x, double y) {
    double value = 0;
    EXPECT_TRUE(g.add_potential(&x, &y, 1, &value));
    return value;
  };
  for (const auto& [px, py] : testing::oracle_points(12)) {
    const double x = 0.3 + px, y = -0.2 + py;
    const double h = 1e-3 * std::max(0.05, std::hypot(px, py));
    const Vec2 a = deflection(g, x, y);
    EXPECT_NEAR(derivative([&](double t) { return psi(t, y); }, x, h), a.x, 1e-9);
    EXPECT_NEAR(derivative([&](double t) { return psi(x, t); }, y, h), a.y, 1e-9);
  }
  const GaussianMass elliptical(0, 0, 0.5, 0.0, 0.7, 0.4);
  double x = 1, y = 1, value = 0;
  EXPECT_FALSE(elliptical.add_potential(&x, &y, 1, &value));
  EXPECT_EQ(value, 0.0);
}

TEST(GaussianProfile, CentreConvergenceAndLight) {
  const GaussianMass g(0.2, 0.1, 0.4, 10.0, 1.5, 0.3);
  const Vec2 a = deflection(g, 0.2, 0.1);
  EXPECT_EQ(a.x, 0.0);
  EXPECT_EQ(a.y, 0.0);
  EXPECT_DOUBLE_EQ(convergence(g, 0.2, 0.1), 1.5);
  // kappa = kappa0 exp(-(q x'^2 + y'^2/q)/(2 sigma^2)) with x' along phi.
  const double c = std::cos(10.0 * kPi / 180), s = std::sin(10.0 * kPi / 180);
  const double x = 0.2 + 0.3 * c - 0.2 * s, y = 0.1 + 0.3 * s + 0.2 * c;  // x' = 0.3, y' = 0.2
  const double expected = 1.5 * std::exp(-(0.4 * 0.09 + 0.04 / 0.4) / (2 * 0.09));
  EXPECT_TRUE(testing::IsClose(convergence(g, x, y), expected, 1e-14));
  const GaussianLight light(0.2, 0.1, 0.4, 10.0, 3.0, 0.3);
  double intensity = 0;
  light.add_intensity(&x, &y, 1, &intensity);
  EXPECT_TRUE(testing::IsClose(intensity, 2.0 * expected, 1e-14));
}

TEST(GaussianMge, SumOfItsGaussians) {
  const std::vector<GaussianComponent> components = {
      {2.0, 0.05, 0.3, 10.0}, {0.7, 0.4, 0.8, -40.0}, {0.1, 3.0, 1.0, 0.0}, {0.05, 12.0, 0.6, 95.0}};
  const MgeMass mge(0.1, -0.3, components);
  for (const auto& [px, py] : testing::oracle_points(10)) {
    const double x = 0.1 + px, y = -0.3 + py;
    double ex = 0, ey = 0, ek = 0;
    for (const auto& c : components) {
      const GaussianMass g(0.1, -0.3, c.q, c.phi, c.kappa0, c.sigma);
      const Vec2 a = deflection(g, x, y);
      ex += a.x;
      ey += a.y;
      ek += convergence(g, x, y);
    }
    const Vec2 a = deflection(mge, x, y);
    EXPECT_TRUE(testing::IsClose(a.x, ex, 1e-14, 1e-16));
    EXPECT_TRUE(testing::IsClose(a.y, ey, 1e-14, 1e-16));
    EXPECT_TRUE(testing::IsClose(convergence(mge, x, y), ek, 1e-14));
  }
}

TEST(GaussianMge, BatchesOfAnyLengthAddToTheOutput) {
  const MgeMass mge(0, 0, {{1.0, 0.3, 0.5, 20.0}, {0.2, 2.0, 0.9, -10.0}});
  const std::size_t n = 150;  // not a multiple of the internal ray block
  std::vector<double> x(n), y(n), ax(n, 1.0), ay(n, -1.0);
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = -2.0 + 0.027 * i;
    y[i] = 1.0 - 0.013 * i;
  }
  mge.add_deflections(x.data(), y.data(), n, ax.data(), ay.data());
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 a = deflection(mge, x[i], y[i]);
    EXPECT_DOUBLE_EQ(ax[i], 1.0 + a.x);
    EXPECT_DOUBLE_EQ(ay[i], -1.0 + a.y);
  }
}

io::JsonNode node_of(const io::Json& json) { return io::JsonNode(json, "model.json", "mass[0]"); }

TEST(GaussianRegistry, MassAndLightForms) {
  const io::Json mass = {{"type", "gaussian"}, {"centre", {0.1, 0.0}}, {"q", 0.5},
                         {"phi", 30.0},        {"kappa0", 2.0},         {"sigma", 0.4}};
  const ProfileSpec spec = parse_profile_spec(node_of(mass));
  const auto profile = make_mass_profile(spec, {});
  EXPECT_EQ(profile->type(), "gaussian");
  EXPECT_DOUBLE_EQ(convergence(*profile, 0.1, 0.0), 2.0);

  const io::Json light = {{"type", "gaussian"}, {"intensity", 3.0}, {"sigma", 0.4}};
  const ProfileSpec light_spec = parse_profile_spec(node_of(light), ProfileRole::kLight);
  double x = 0, y = 0, value = 0;
  make_light_profile(light_spec, {})->add_intensity(&x, &y, 1, &value);
  EXPECT_DOUBLE_EQ(value, 3.0);
  EXPECT_EQ(spec_to_json(light_spec)["intensity"], 3.0);
  // The light form does not take kappa0, nor the mass form intensity.
  EXPECT_THROW(parse_profile_spec(node_of(mass), ProfileRole::kLight), core::DataError);
  EXPECT_THROW(parse_profile_spec(node_of(light)), core::DataError);
}

TEST(GaussianRegistry, BadInputNamesTheKey) {
  auto rejects = [](io::Json json, const std::string& key) {
    try {
      parse_profile_spec(node_of(json));
      ADD_FAILURE() << "accepted " << json.dump();
    } catch (const core::DataError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("model.json"), std::string::npos) << e.what();
    }
  };
  const io::Json good = {{"type", "gaussian"}, {"kappa0", 1.0}, {"sigma", 0.4}};
  auto with = [&](const std::string& key, io::Json value) {
    io::Json j = good;
    j[key] = value;
    return j;
  };
  rejects(with("sigma", 0.0), "sigma");
  rejects(with("sigma", -1.0), "sigma");
  rejects(with("q", 1.2), "q");
  rejects(with("q", 0.0), "q");
  rejects(with("kappa_0", 1.0), "kappa_0");
  io::Json missing = good;
  missing.erase("sigma");
  rejects(missing, "sigma");
}

TEST(GaussianRegistry, MgeFromJson) {
  const io::Json mge = {{"type", "mge"},
                        {"centre", {0.0, 0.1}},
                        {"gaussians",
                         {{{"kappa0", 1.0}, {"sigma", 0.2}, {"q", 0.7}, {"phi", 10.0}},
                          {{"kappa0", 0.3}, {"sigma", 1.5}, {"e1", 0.1}, {"e2", -0.05}}}}};
  const ProfileSpec spec = parse_profile_spec(node_of(mge));
  ASSERT_EQ(spec.components.size(), 2u);
  const auto profile = make_mass_profile(spec, {});
  EXPECT_EQ(profile->type(), "mge");
  EXPECT_DOUBLE_EQ(convergence(*profile, 0.0, 0.1), 1.3);
  io::Json bad = mge;
  bad["gaussians"][1]["sigma"] = -0.1;
  EXPECT_THROW(parse_profile_spec(node_of(bad)), core::DataError);
}

}  // namespace
}  // namespace sublens::profiles
