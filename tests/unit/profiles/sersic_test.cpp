// Sersic and cored Sersic: b_n by the half-light property (own quadrature), the conventions,
// the r_b -> 0 limit, and the decomposed deflections against the Keeton quadrature.
#include "profiles/sersic.hpp"

#include <cmath>
#include <tuple>

#include <gtest/gtest.h>

#include "core/error.hpp"
#include "core/numerics.hpp"
#include "io/json.hpp"
#include "profiles/gaussian_oracle.hpp"
#include "profiles/registry.hpp"
#include "support/test_support.hpp"

namespace sublens::profiles {
namespace {

SersicShape sersic(double n, double re, double intensity = 1.0) {
  SersicShape s;
  s.intensity = intensity;
  s.effective_radius = re;
  s.sersic_index = n;
  return s;
}

SersicShape cored(double n, double re, double rb, double gamma = 0.0, double alpha = 2.0) {
  SersicShape s = sersic(n, re);
  s.cored = true;
  s.radius_break = rb;
  s.gamma = gamma;
  s.alpha = alpha;
  return s;
}

// Max relative deflection error over 0.01"-5" of the decomposed mass against the quadrature.
double worst_against_oracle(const SersicShape& shape, double q, double phi,
                            const DecompositionSettings& settings) {
  const double cx = 0.02, cy = -0.03;
  const SersicMass mass(cx, cy, q, phi, shape, 1.0, settings);
  const SersicRadial radial(shape);
  auto kappa_xi = [&](double xi) { return radial.value(std::sqrt(q) * xi); };  // circularised
  double worst = 0;
  for (const auto& [px, py] : testing::oracle_points(16)) {
    const double x = cx + px, y = cy + py;
    const auto [ox, oy] = testing::keeton_deflection(kappa_xi, cx, cy, q, phi, x, y, 1e-12);
    double ax = 0, ay = 0;
    mass.add_deflections(&x, &y, 1, &ax, &ay);
    worst = testing::worst_of(worst, std::hypot(ax - ox, ay - oy) / std::hypot(ox, oy));
  }
  return worst;
}

DecompositionSettings paper(double re) {
  return DecompositionSettings::sersic_family(core::Numerics{}, re);
}

// Settings that reach ~1e-5 and better: 60 Gaussians over [1e-4, 100] R_e.
DecompositionSettings accurate(double re) {
  DecompositionSettings s = paper(re);
  s.gaussians = 60;
  s.sigma_min = 1e-4 * re;
  s.sigma_max = 100.0 * re;
  return s;
}

TEST(SersicLight, CiottiBertinHalvesTheLight) {
  for (double n : {0.5, 1.0, 2.0, 4.0, 6.0}) {
    const SersicRadial profile(sersic(n, 1.0));
    // Light inside R: int I(t) t dt in ln t with Simpson; total to 1e4 R_e.
    auto light = [&](double upper) {
      return testing::integrate_adaptive(
          [&](double u) {
            const double t = std::exp(u);
            return profile.value(t) * t * t;
          },
          std::log(1e-12), std::log(upper), 1e-16);
    };
    const double fraction = light(1.0) / light(1e4);
    // The asymptotic series errs in b by 4e-4 at n = 0.5, 4e-5 at n = 1, 5e-6 at n = 2.
    EXPECT_NEAR(fraction, 0.5, n < 1 ? 2e-4 : n < 2 ? 3e-5 : 1e-5) << "n " << n;
  }
  EXPECT_NEAR(sersic_b(4.0), 7.669249, 1e-6);  // Ciotti & Bertin's b(4)
}

TEST(SersicLight, ConventionsAndNormalisation) {
  const double q = 0.6, phi = 35.0;
  const SersicLight plain(0.1, 0.2, q, phi, sersic(2.0, 0.7, 3.0));
  const double c = std::cos(phi * 3.14159265358979323846 / 180), s = std::sin(phi * 3.14159265358979323846 / 180);
  // A point with x' = 0.5, y' = 0.3: R = sqrt(q x'^2 + y'^2/q).
  const double x = 0.1 + 0.5 * c - 0.3 * s, y = 0.2 + 0.5 * s + 0.3 * c;
  const double R = std::sqrt(q * 0.25 + 0.09 / q);
  const double b = sersic_b(2.0);
  double value = 0;
  plain.add_intensity(&x, &y, 1, &value);
  EXPECT_TRUE(testing::IsClose(value, 3.0 * std::exp(-b * (std::sqrt(R / 0.7) - 1.0)), 1e-13));
  // Cored: the intensity parameter is I(r_b).
  const SersicRadial core(cored(1.5, 0.8, 0.1, 0.3, 4.0));
  EXPECT_TRUE(testing::IsClose(core.value(0.1), 1.0, 1e-13));
  // Far outside the core the cored form approaches a Sersic of the same shape.
  const SersicRadial plain_shape(sersic(1.5, 0.8));
  EXPECT_TRUE(testing::IsClose(core.value(5.0) / core.value(4.0),
                               plain_shape.value(5.0) / plain_shape.value(4.0), 1e-6));
}

TEST(SersicLimit, BreakRadiusToZeroIsSersic) {
  // r_b -> 0: the cored profile becomes a Sersic with I_e = I_b e^(-b_n); the approach is slow,
  // as (r_b/R_e)^(1/n) through the normalisation I'.
  const double n = 3.0, re = 0.9, b = sersic_b(n);
  const SersicRadial plain(sersic(n, re, 1.0));
  double previous = HUGE_VAL;
  for (double rb : {1e-6, 1e-12, 1e-18}) {
    SersicShape core = cored(n, re, rb);
    core.intensity = std::exp(b);
    const SersicRadial cored_profile(core);
    double worst = 0;
    for (double r : {0.01, 0.1, 1.0, 5.0}) {
      worst = testing::worst_of(worst, std::abs(cored_profile.value(r) / plain.value(r) - 1.0));
    }
    EXPECT_LT(worst, 10.0 * b * std::cbrt(rb / re)) << rb;
    EXPECT_LT(worst, 0.05 * previous) << rb;
    previous = worst;
  }
  SersicShape core = cored(n, re, 1e-18);
  core.intensity = std::exp(b);
  const SersicMass cored_mass(0, 0, 0.7, 10, core, 1.0, accurate(re));
  const SersicMass plain_mass(0, 0, 0.7, 10, sersic(n, re), 1.0, accurate(re));
  for (const auto& [x, y] : testing::oracle_points(10)) {
    double ax = 0, ay = 0, bx = 0, by = 0;
    cored_mass.add_deflections(&x, &y, 1, &ax, &ay);
    plain_mass.add_deflections(&x, &y, 1, &bx, &by);
    EXPECT_LT(std::hypot(ax - bx, ay - by), 1e-4 * std::hypot(bx, by));
  }
}

TEST(SersicMassDeflection, PaperEquationOneWithPaperSettings) {
  // The paper's cored Sersic (gamma 0, alpha 2) with its decomposition settings.
  const double e = worst_against_oracle(cored(2.5, 0.8, 0.05), 0.7, 25.0, paper(0.8));
  EXPECT_LT(e, 1e-6);  // measured 2.2e-8
  EXPECT_LT(worst_against_oracle(cored(1.0, 1.5, 0.2), 0.25, -60.0, paper(1.5)), 1e-5);
}

TEST(SersicMassDeflection, CoreWiderThanEffectiveRadiusKeepsItsOuterMass) {
  // Light fits give cored Sersics with r_b >> r_e (our p1 fit: r_e 0.005" at its prior's
  // floor, r_b 0.29" and 0.96"). Sigma in [0.01, 50] r_e would end at 0.25": measured
  // deflection errors 0.14 and 0.39 at 1". The settings scale with max(r_e, r_b).
  for (const auto& [n, rb, q] : {std::tuple{7.56, 0.294, 0.45}, std::tuple{4.72, 0.962, 0.48}}) {
    const SersicShape shape = cored(n, 0.005, rb);
    EXPECT_GT(worst_against_oracle(shape, q, -45.0, paper(0.005)), 0.1) << n;
    const auto settings = DecompositionSettings::sersic_family(core::Numerics{}, 0.005, rb);
    EXPECT_LT(worst_against_oracle(shape, q, -45.0, settings), 1e-4) << n;
  }
  // Through the registry, as the decomposed model builds its stars.
  const io::Json json = {{"type", "cored_sersic"}, {"centre", {0.02, -0.03}}, {"q", 0.48},
                         {"phi", -45.0}, {"intensity", 1.0}, {"effective_radius", 0.005},
                         {"sersic_index", 4.72}, {"radius_break", 0.962}};
  const auto mass = make_mass_profile(parse_profile_spec(io::JsonNode(json, "model.json", "stars")), {});
  const double x = 0.02 + 1.0, y = -0.03;
  double ax = 0, ay = 0;
  mass->add_deflections(&x, &y, 1, &ax, &ay);
  const auto settings = DecompositionSettings::sersic_family(core::Numerics{}, 0.005, 0.962);
  const SersicMass direct(0.02, -0.03, 0.48, -45.0, cored(4.72, 0.005, 0.962), 1.0, settings);
  double bx = 0, by = 0;
  direct.add_deflections(&x, &y, 1, &bx, &by);
  EXPECT_DOUBLE_EQ(ax, bx);
  EXPECT_DOUBLE_EQ(ay, by);
}

TEST(SersicMassDeflection, CuspySersicNeedsWiderSettings) {
  // Measured with the paper's settings: n = 1: 1.7e-4, n = 4: 4e-2 (the cusp below
  // 0.01 R_e = 0.008" is missing at the 0.01" point); with `accurate`: 5e-8 and 1.7e-5.
  EXPECT_LT(worst_against_oracle(sersic(1.0, 0.8), 0.6, 30.0, paper(0.8)), 1e-3);
  EXPECT_LT(worst_against_oracle(sersic(4.0, 0.8), 0.6, 30.0, paper(0.8)), 0.15);
  EXPECT_LT(worst_against_oracle(sersic(1.0, 0.8), 0.6, 30.0, accurate(0.8)), 1e-6);
  EXPECT_LT(worst_against_oracle(sersic(4.0, 0.8), 0.6, 30.0, accurate(0.8)), 1e-4);
  EXPECT_LT(worst_against_oracle(sersic(2.5, 1.0), 0.85, -20.0, accurate(1.0)), 3e-5);
}

TEST(SersicMassDeflection, FallbackCoversEulerFailures) {
  // n = 0.5 (near-Gaussian) and alpha = 5 (branch points inside Euler's sector).
  SersicMass gaussian_like(0, 0, 0.7, 0, cored(0.5, 0.8, 0.05), 1.0, paper(0.8));
  EXPECT_EQ(gaussian_like.decomposition().method, DecompositionMethod::kLeastSquares);
  EXPECT_LT(worst_against_oracle(cored(0.5, 0.8, 0.05), 0.7, 10.0, paper(0.8)), 5e-3);
  EXPECT_LT(worst_against_oracle(cored(0.6, 0.8, 0.1), 0.7, 10.0, accurate(0.8)), 3e-4);
  EXPECT_LT(worst_against_oracle(cored(4.0, 1.2, 0.1, 0.2, 5.0), 0.5, 40.0, accurate(1.2)), 3e-4);
}

TEST(SersicMassDeflection, DivergenceIsTwiceKappa) {
  const SersicMass mass(0.0, 0.0, 0.5, 15.0, cored(2.0, 0.8, 0.1), 1.3, accurate(0.8));
  auto field = [&](double x, double y, int component) {
    double ax = 0, ay = 0;
    mass.add_deflections(&x, &y, 1, &ax, &ay);
    return component == 0 ? ax : ay;
  };
  for (const auto& [x, y] : testing::oracle_points(10)) {
    const double h = 1e-3 * std::max(0.05, std::hypot(x, y));
    const double div = (field(x + h, y, 0) - field(x - h, y, 0) + field(x, y + h, 1) -
                        field(x, y - h, 1)) / (2 * h);
    double kappa = 0;
    mass.add_convergence(&x, &y, 1, &kappa);
    EXPECT_NEAR(div, 2.0 * kappa, 2e-4 * kappa + 1e-7) << x << " " << y;
  }
}

io::JsonNode node_of(const io::Json& json) { return io::JsonNode(json, "model.json", "source"); }

TEST(SersicRegistry, MassAndLightForms) {
  const io::Json json = {{"type", "cored_sersic"}, {"intensity", 0.5}, {"effective_radius", 0.8},
                         {"sersic_index", 2.0},    {"radius_break", 0.05}, {"q", 0.7},
                         {"mass_to_light", 2.0}};
  const ProfileSpec spec = parse_profile_spec(node_of(json));
  EXPECT_DOUBLE_EQ(spec.values.at("gamma"), 0.0);  // paper defaults
  EXPECT_DOUBLE_EQ(spec.values.at("alpha"), 2.0);
  const auto mass = make_mass_profile(spec, {});
  EXPECT_EQ(mass->type(), "cored_sersic");
  double x = 0.05, y = 0.0, kappa = 0;  // on the major axis at r_b: R = sqrt(q) r_b
  mass->add_convergence(&x, &y, 1, &kappa);
  const SersicRadial radial(cored(2.0, 0.8, 0.05));
  EXPECT_TRUE(testing::IsClose(kappa, 2.0 * 0.5 * radial.value(std::sqrt(0.7) * 0.05), 1e-13));
  // The light form has no mass_to_light.
  EXPECT_THROW(parse_profile_spec(node_of(json), ProfileRole::kLight), core::DataError);
  io::Json light = json;
  light.erase("mass_to_light");
  const auto source = make_light_profile(parse_profile_spec(node_of(light), ProfileRole::kLight), {});
  double intensity = 0;
  source->add_intensity(&x, &y, 1, &intensity);
  EXPECT_TRUE(testing::IsClose(intensity, kappa / 2.0, 1e-13));
  io::Json bad = json;
  bad["sersic_index"] = 0.0;
  EXPECT_THROW(parse_profile_spec(node_of(bad)), core::DataError);
  bad = json;
  bad["effective_radius"] = -1.0;
  EXPECT_THROW(parse_profile_spec(node_of(bad)), core::DataError);
}

}  // namespace
}  // namespace sublens::profiles

// The vectorised loop (one log, two exps from R^2 for alpha = 2) against the scalar
// SersicRadial::value at sqrt(R^2), for every branch: plain, cored alpha = 2 with and without
// gamma, and a general alpha.
TEST(SersicRadialFastPath, MatchesScalarProfileEverywhere) {
  struct Case {
    sublens::profiles::SersicShape shape;
    const char* label;
  };
  const Case cases[] = {
      {{false, 1.3, 0.4, 4.0, 0.0, 0.0, 2.0}, "sersic n=4"},
      {{false, 0.2, 0.11, 0.6, 0.0, 0.0, 2.0}, "sersic n=0.6"},
      {{true, 2.0, 0.11, 2.0, 0.01, 0.0, 2.0}, "cored Table 1"},
      {{true, 2.0, 0.3, 1.5, 0.05, 0.4, 2.0}, "cored gamma"},
      {{true, 2.0, 0.3, 3.0, 0.05, 0.2, 3.5}, "cored alpha 3.5"},
  };
  std::vector<double> radius2, fast;
  for (int k = -300; k <= 300; ++k) radius2.push_back(std::pow(10.0, k / 60.0) * 1e-4);  // 1e-9 .. 1e6 arcsec^2
  radius2.push_back(0.0);
  for (const auto& c : cases) {
    const sublens::profiles::SersicRadial radial(c.shape);
    fast.assign(radius2.size(), 0.0);
    radial.add_values_from_squared(radius2.data(), radius2.size(), fast.data());
    for (std::size_t i = 0; i < radius2.size(); ++i) {
      const double exact = radial.value(std::sqrt(radius2[i]));
      if (exact < 1e-250) {
        EXPECT_LT(fast[i], 1e-250) << c.label << " R^2 " << radius2[i];
        continue;
      }
      EXPECT_NEAR(fast[i] / exact, 1.0, 1e-12) << c.label << " R^2 " << radius2[i];
    }
  }
}
