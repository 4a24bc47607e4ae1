// NFW: spherical against lenstronomy (conventions converted here), the X = 1 branch, derivatives
// and potential; elliptical (decomposed) against the Keeton quadrature.
#include "profiles/nfw.hpp"

#include <cmath>
#include <fstream>
#include <iostream>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "core/numerics.hpp"
#include "geometry/ellipse.hpp"
#include "io/json.hpp"
#include "profiles/gaussian_oracle.hpp"
#include "profiles/registry.hpp"
#include "support/test_support.hpp"

namespace sublens::profiles {
namespace {

TEST(NfwReference, SphericalMatchesLenstronomy) {
  std::ifstream file(testing::shared_reference("nfw_spherical.json"));
  ASSERT_TRUE(file) << "missing reference file";
  const auto ref = nlohmann::json::parse(file);
  const auto xs = ref["points"]["x"].get<std::vector<double>>();
  const auto ys = ref["points"]["y"].get<std::vector<double>>();
  int cases = 0;
  for (const auto& c : ref["cases"]) {
    // lenstronomy's alpha_Rs = |alpha|(Rs) = 4 kappa_s Rs (1 + ln 1/2).
    const double rs = c["kwargs"]["Rs"], alpha_rs = c["kwargs"]["alpha_Rs"];
    const double kappa_s = alpha_rs / (4.0 * rs * (1.0 + std::log(0.5)));
    const NfwSpherical nfw(c["kwargs"]["center_x"], c["kwargs"]["center_y"], kappa_s, rs);
    for (std::size_t i = 0; i < xs.size(); ++i) {
      double ax = 0, ay = 0, kappa = 0, psi = 0;
      nfw.add_deflections(&xs[i], &ys[i], 1, &ax, &ay);
      nfw.add_convergence(&xs[i], &ys[i], 1, &kappa);
      ASSERT_TRUE(nfw.add_potential(&xs[i], &ys[i], 1, &psi));
      const double lx = c["lenstronomy"]["alpha_x"][i], ly = c["lenstronomy"]["alpha_y"][i];
      // lenstronomy's own rounding reaches ~7e-12 relative at 0.01".
      EXPECT_LE(std::hypot(ax - lx, ay - ly), 1e-11 * std::hypot(lx, ly) + 1e-15) << i;
      EXPECT_TRUE(testing::IsClose(kappa, double(c["lenstronomy"]["kappa"][i]), 1e-10)) << i;
      EXPECT_TRUE(testing::IsClose(psi, double(c["lenstronomy"]["potential"][i]), 1e-11, 5e-14))
          << i;
    }
    ++cases;
  }
  EXPECT_EQ(cases, 4);
}

TEST(NfwFunctions, ContinuousThroughTheUnitBranch) {
  EXPECT_DOUBLE_EQ(nfw_F(1.0), 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(nfw_G(1.0), 1.0);
  // Against mpmath 1.3.0 at 40 digits ({t, G(1 + t), F(1 + t)}), inside and outside the Taylor
  // window. The closed forms lose ~1.5 digits to cancellation at the window's edge.
  const double table[][3] = {{-0.2, 1.1552453009332421824, 0.43123694703678383989},
                             {-0.051, 1.035261138812405944, 0.35474339593362049895},
                             {-0.049, 1.0338290511394103768, 0.35386406907405283302},
                             {-0.01, 1.006713678846640298, 0.33737079631358281443},
                             {-0.001, 1.0006671336764541791, 0.33373370507962936793},
                             {0.001, 0.9993337996574061387, 0.33293370444470829478},
                             {0.01, 0.99337965975688264921, 0.32937016134912193003},
                             {0.049, 0.96841492498227279117, 0.3145892472956166655},
                             {0.051, 0.96717003248202819684, 0.31385902159608228563},
                             {0.2, 0.88295417853761896782, 0.26601323059632052767}};
  for (const auto& row : table) {
    EXPECT_TRUE(testing::IsClose(nfw_G(1.0 + row[0]), row[1], 1e-15)) << row[0];
    EXPECT_TRUE(testing::IsClose(nfw_F(1.0 + row[0]), row[2], 5e-14)) << row[0];
  }
  // Very close to 1: F = 1/3 - 2/5 t + O(t^2).
  EXPECT_NEAR(nfw_F(1.0 + 1e-9), 1.0 / 3.0 - 0.4e-9, 1e-16);
  // Mass conservation: d/dX [X^2 F_mean] with F_mean = 2 g / X^2 gives 2 X F (own derivative).
  for (double X : {0.01, 0.3, 0.97, 1.0, 1.02, 3.0, 40.0}) {
    const double h = 1e-4 * X;
    const double dg = (nfw_g(X + h) - nfw_g(X - h)) / (2 * h);
    EXPECT_TRUE(testing::IsClose(dg, X * nfw_F(X), 1e-7)) << X;  // g'(X) = X F(X)
  }
  // The complex continuation agrees with the real function just off the axis.
  for (double X : {0.2, 0.9, 2.0, 10.0}) {
    const auto z = nfw_F(std::complex<double>(X, 1e-9 * X));
    EXPECT_TRUE(testing::IsClose(z.real(), nfw_F(X), 1e-8)) << X;
  }
}

TEST(NfwFunctions, SmallRadiusDeflectionKeepsItsDigits) {
  // g(X) = (X^2/4)(2 ln(2/X) - 1) + O(X^4 ln X) (from arccosh(1/X) = ln(2/X) - X^2/4 + ... and
  // 1/sqrt(1 - X^2) = 1 + X^2/2 + ...): the next term is X^2 relative, below 1e-12 here. The
  // plain ln(X/2) + G(X) has lost every digit by X = 1e-8.
  for (double X : {1e-12, 1e-9, 1e-7}) {
    const double series = 0.25 * X * X * (2.0 * std::log(2.0 / X) - 1.0);
    EXPECT_TRUE(testing::IsClose(nfw_g(X), series, 1e-12)) << X;
  }
}

TEST(NfwFunctions, TabulatedDeflectionKernelMatchesTheClosedForms) {
  // Across the table (cell edges, X = 1, both branches) and beyond its ends.
  double worst = 0.0;
  for (double log_t = -40.0; log_t < 40.0; log_t += 3.1e-4) {
    const double t = std::exp(log_t);
    worst = testing::worst_of(worst, std::abs(nfw_deflection_kernel(t) / nfw_deflection_kernel_direct(t) - 1.0));
  }
  EXPECT_LT(worst, 1e-12);
  for (double t : {0.25, 0.5, 1.0, 2.0, std::ldexp(1.0, -44), std::ldexp(1.0, 44)})
    EXPECT_TRUE(testing::IsClose(nfw_deflection_kernel(t), nfw_deflection_kernel_direct(t), 1e-15)) << t;
  // The slope identity behind the table: d(g/t)/dt = (F/2 - g/t)/t.
  for (double X : {0.01, 0.5, 1.0, 2.0, 50.0}) {
    const double t = X * X, h = 1e-5 * t;
    const double slope = (nfw_deflection_kernel_direct(t + h) - nfw_deflection_kernel_direct(t - h)) / (2 * h);
    EXPECT_TRUE(testing::IsClose(slope, (0.5 * nfw_F(X) - nfw_deflection_kernel_direct(t)) / t, 1e-7)) << X;
  }
}

TEST(NfwDerivatives, SphericalPotentialAndDivergence) {
  const NfwSpherical nfw(0.1, -0.2, 0.4, 1.3);
  auto eval = [&](double x, double y, int what) {
    double ax = 0, ay = 0, psi = 0;
    nfw.add_deflections(&x, &y, 1, &ax, &ay);
    nfw.add_potential(&x, &y, 1, &psi);
    return what == 0 ? ax : what == 1 ? ay : psi;
  };
  for (const auto& [px, py] : testing::oracle_points(12)) {
    const double x = 0.1 + px, y = -0.2 + py;
    const double h = 1e-3 * std::hypot(px, py);
    // Fourth-order central differences.
    const double dpsi_dx = (-eval(x + 2 * h, y, 2) + 8 * eval(x + h, y, 2) -
                            8 * eval(x - h, y, 2) + eval(x - 2 * h, y, 2)) / (12 * h);
    const double dpsi_dy = (-eval(x, y + 2 * h, 2) + 8 * eval(x, y + h, 2) -
                            8 * eval(x, y - h, 2) + eval(x, y - 2 * h, 2)) / (12 * h);
    EXPECT_NEAR(dpsi_dx, eval(x, y, 0), 1e-7 * std::abs(eval(x, y, 0)) + 1e-9);
    EXPECT_NEAR(dpsi_dy, eval(x, y, 1), 1e-7 * std::abs(eval(x, y, 1)) + 1e-9);
    const double div = (-eval(x + 2 * h, y, 0) + 8 * eval(x + h, y, 0) - 8 * eval(x - h, y, 0) +
                        eval(x - 2 * h, y, 0) - eval(x, y + 2 * h, 1) + 8 * eval(x, y + h, 1) -
                        8 * eval(x, y - h, 1) + eval(x, y - 2 * h, 1)) / (12 * h);
    double kappa = 0;
    nfw.add_convergence(&x, &y, 1, &kappa);
    EXPECT_NEAR(div, 2.0 * kappa, 1e-7 * kappa);
  }
  // The centre: finite, zero deflection.
  double x = 0.1, y = -0.2, ax = 1, ay = 1;
  nfw.add_deflections(&x, &y, 1, &ax, &ay);
  EXPECT_NEAR(ax, 1.0, 1e-5);
  EXPECT_NEAR(ay, 1.0, 1e-5);
}

double worst_elliptical(double q, double rs, const DecompositionSettings& settings) {
  const double cx = -0.05, cy = 0.04, phi = 30.0, kappa_s = 0.3;
  const NfwElliptical nfw(cx, cy, q, phi, kappa_s, rs, settings);
  const NfwRadial radial(kappa_s, rs);
  auto kappa_xi = [&](double xi) { return radial.value(xi); };  // major-axis radius already
  double worst = 0;
  for (const auto& [px, py] : testing::oracle_points(16)) {
    const double x = cx + px, y = cy + py;
    const auto [ox, oy] = testing::keeton_deflection(kappa_xi, cx, cy, q, phi, x, y, 1e-12);
    double ax = 0, ay = 0;
    nfw.add_deflections(&x, &y, 1, &ax, &ay);
    worst = testing::worst_of(worst, std::hypot(ax - ox, ay - oy) / std::hypot(ox, oy));
  }
  return worst;
}

TEST(NfwElliptical, DecomposedAgainstKeetonQuadrature) {
  const core::Numerics numerics;
  for (double q : {0.7, 0.45}) {
    for (double rs : {0.3, 1.0, 5.0}) {
      // The paper's settings: measured 7e-5 (r_s 0.3") to 1e-3 (r_s 5", where 0.01" is only
      // 4 sigma_min); Euler alone reaches only ~1e-2 there, the least-squares fit does this.
      EXPECT_LT(worst_elliptical(q, rs, DecompositionSettings::nfw(numerics, rs)), 3e-3)
          << q << " " << rs;
      // 60 Gaussians over [1e-6, 2000] r_s: measured <= 1.7e-6.
      DecompositionSettings accurate = DecompositionSettings::nfw(numerics, rs);
      accurate.gaussians = 60;
      accurate.sigma_min = 1e-6 * rs;
      accurate.sigma_max = 2000.0 * rs;
      EXPECT_LT(worst_elliptical(q, rs, accurate), 1e-5) << q << " " << rs;
    }
  }
}

TEST(NfwElliptical, ConvergenceUsesTheMajorAxisRadius) {
  const double q = 0.5;
  const NfwElliptical nfw(0, 0, q, 90.0, 0.2, 1.0, DecompositionSettings::nfw({}, 1.0));
  // Major axis along +y: the point (0, 0.8) has x' = 0.8, y' = 0; (0.4, 0) has y' = -0.4, R = 0.8.
  double x1 = 0.0, y1 = 0.8, x2 = 0.4, y2 = 0.0, k1 = 0, k2 = 0;
  nfw.add_convergence(&x1, &y1, 1, &k1);
  nfw.add_convergence(&x2, &y2, 1, &k2);
  EXPECT_TRUE(testing::IsClose(k1, 0.4 * nfw_F(0.8), 1e-14));
  EXPECT_TRUE(testing::IsClose(k2, k1, 1e-14));
}

TEST(NfwRegistry, SphericalAndElliptical) {
  const io::Json round = {{"type", "nfw"}, {"kappa_s", 0.2}, {"scale_radius", 1.5},
                          {"centre", {0.8, 0.1}}};
  const auto spherical = make_mass_profile(parse_profile_spec(io::JsonNode(round, "m.json")), {});
  EXPECT_EQ(spherical->type(), "nfw");
  EXPECT_NE(dynamic_cast<const NfwSpherical*>(spherical.get()), nullptr);
  io::Json flat = round;
  flat["q"] = 0.8;
  const auto elliptical = make_mass_profile(parse_profile_spec(io::JsonNode(flat, "m.json")), {});
  EXPECT_NE(dynamic_cast<const NfwElliptical*>(elliptical.get()), nullptr);
  io::Json bad = round;
  bad["scale_radius"] = 0.0;
  EXPECT_THROW(parse_profile_spec(io::JsonNode(bad, "m.json")), core::DataError);
}

}  // namespace
}  // namespace sublens::profiles

namespace sublens::profiles {
namespace {

// The windowed decomposition (ProfileContext::deflection_window): fitted only inside the rays'
// radius, it must be about as accurate there as the paper's 30 Gaussians over the whole range
// (within 3x), with half the Gaussians. Table 2's scale radii (10-50"), a 4" window.
// A windowed profile against the whole-plane one at (1.3, -0.4), inside the window: the
// deflections agree to `relative` of the reference's modulus.
void expect_same_deflection_at_one_point(const MassProfile& windowed, const MassProfile& whole, double relative) {
  const double x = 1.3, y = -0.4;
  double a[2] = {0, 0}, b[2] = {0, 0};
  windowed.add_deflections(&x, &y, 1, &a[0], &a[1]);
  whole.add_deflections(&x, &y, 1, &b[0], &b[1]);
  EXPECT_NEAR(a[0], b[0], relative * std::hypot(b[0], b[1]));
  EXPECT_NEAR(a[1], b[1], relative * std::hypot(b[0], b[1]));
}

double worst_elliptical_inside(double q, double rs, double window, const DecompositionSettings& settings) {
  const double cx = -0.05, cy = 0.04, phi = 30.0, kappa_s = 0.05;
  const NfwElliptical nfw(cx, cy, q, phi, kappa_s, rs, settings);
  const NfwRadial radial(kappa_s, rs);
  auto kappa_xi = [&](double xi) { return radial.value(xi); };
  double worst = 0;
  const double golden = 2.39996322972865332;
  for (int i = 0; i < 40; ++i) {
    // From 0.05" (inside it the central image, whose noise simulate inflates) to the window.
    const double r = 0.05 * std::pow(window / 0.05, i / 39.0);
    const double x = cx + r * std::cos(golden * i), y = cy + r * std::sin(golden * i);
    const auto [ox, oy] = testing::keeton_deflection(kappa_xi, cx, cy, q, phi, x, y, 1e-12);
    double ax = 0, ay = 0;
    nfw.add_deflections(&x, &y, 1, &ax, &ay);
    worst = testing::worst_of(worst, std::hypot(ax - ox, ay - oy) / std::hypot(ox, oy));
  }
  return worst;
}

TEST(NfwElliptical, WindowedDecompositionInsideTheRays) {
  const core::Numerics numerics;
  const double window = 4.0;
  for (double q : {0.85, 0.5}) {
    for (double rs : {10.0, 20.0, 50.0}) {
      const DecompositionSettings full = DecompositionSettings::nfw(numerics, rs);
      const DecompositionSettings windowed = DecompositionSettings::nfw_window(numerics, rs, window);
      EXPECT_TRUE(windowed.least_squares_only);
      EXPECT_LE(windowed.gaussians, 16) << rs;
      EXPECT_LE(windowed.sigma_max, DecompositionSettings::window_sigma_factor * window);
      const double full_error = worst_elliptical_inside(q, rs, window, full);
      const double windowed_error = worst_elliptical_inside(q, rs, window, windowed);
      // Measured 5e-4 - 2.9e-3 against the paper's 3e-4 - 2.3e-3 (30 Gaussians), both from
      // sigma_min = 0.0005 r_s, which limits the inner radii.
      EXPECT_LT(windowed_error, std::min(3.0 * full_error, 3e-3)) << q << " " << rs << " full " << full_error;
      std::cout << "q " << q << " rs " << rs << ": " << windowed.gaussians << " Gaussians " << windowed_error
                << " (30: " << full_error << ")\n";
    }
  }
  // Through the registry: the window comes from the context.
  profiles::ProfileContext context;
  context.deflection_window = window;
  const auto spec = parse_profile_spec(io::JsonNode(io::parse_json(R"({"type": "nfw", "centre": [0.0, 0.0],
      "q": 0.7, "phi": 10, "kappa_s": 0.05, "scale_radius": 20})", "nfw.json")));
  profiles::ProfileContext whole;
  const auto near = make_mass_profile(spec, context), everywhere = make_mass_profile(spec, whole);
  expect_same_deflection_at_one_point(*near, *everywhere, 3e-3);
}

}  // namespace
}  // namespace sublens::profiles

namespace sublens::profiles {
namespace {

// The series of F about X = 0 (nfw_series.hpp) against the closed form.
TEST(NfwSeries, ConvergenceSeriesMatchesClosedForm) {
  const NfwSeriesTable& table = nfw_series_table();
  EXPECT_NEAR(table.alpha[0], std::log(2.0) - 1.0, 1e-16);  // F -> ln(2/X) - 1
  EXPECT_EQ(table.beta[0], -1.0);
  for (double X : {1e-4, 0.01, 0.1, 0.3, 0.5, 0.7}) {
    const double w = X * X, L = std::log(X);
    double sum = 0, power = 1;
    for (int k = 0; k < kNfwSeriesMax; ++k, power *= w) sum += (table.alpha[k] + table.beta[k] * L) * power;
    EXPECT_TRUE(testing::IsClose(sum, nfw_F(X), 2e-15)) << X;
  }
}

// Worst relative deflection error of the windowed series against Keeton's quadrature, at
// radii 1e-3" to the window (golden-angle spread, plus both axes at the window).
double worst_series(double q, double rs, double window, bool& used_series) {
  const double cx = -0.05, cy = 0.04, phi = 30.0, kappa_s = 0.05;
  const NfwElliptical nfw(cx, cy, q, phi, kappa_s, rs, DecompositionSettings::nfw({}, rs), window,
                          DecompositionSettings::nfw_window({}, rs, window));
  used_series = nfw.uses_series();
  // Not NfwRadial: it clips R below 1e-6", which moves ~1e-13 of mass and shows as a 1/r
  // error at small r, larger than the series' own.
  auto kappa_xi = [&](double xi) { return 2.0 * kappa_s * nfw_F(std::max(xi, 1e-300) / rs); };
  std::vector<std::pair<double, double>> offsets;
  const double golden = 2.39996322972865332;
  for (int i = 0; i < 40; ++i) {
    const double r = 1e-3 * std::pow(window / 1e-3, i / 39.0);
    offsets.push_back({r * std::cos(golden * i), r * std::sin(golden * i)});
  }
  const double c = std::cos(phi * geometry::kDegree), s = std::sin(phi * geometry::kDegree);
  for (double r : {window, 0.5 * window}) {
    offsets.push_back({r * c, r * s});    // major axis
    offsets.push_back({-r * s, r * c});   // minor axis
  }
  std::vector<double> xs, ys;
  for (const auto& [dx, dy] : offsets) {
    xs.push_back(cx + dx);
    ys.push_back(cy + dy);
  }
  std::vector<double> ax(xs.size(), 0.0), ay(xs.size(), 0.0);
  nfw.add_deflections(xs.data(), ys.data(), xs.size(), ax.data(), ay.data());
  double worst = 0;
  for (std::size_t i = 0; i < xs.size(); ++i) {
    const auto [ox, oy] = testing::keeton_deflection(kappa_xi, cx, cy, q, phi, xs[i], ys[i], 1e-14);
    worst = testing::worst_of(worst, std::hypot(ax[i] - ox, ay[i] - oy) / std::hypot(ox, oy));
  }
  return worst;
}

TEST(NfwSeries, ExactAgainstKeetonQuadratureInsideTheWindow) {
  // Table 2's r_s (10-50") and a 4.3" window (the likelihood's 3" mask, its sub-grid and
  // blurring ring, and the centre's offset), for q down to where the series still serves.
  for (double q : {0.95, 0.85, 0.7, 0.5, 0.35}) {
    for (double rs : {10.0, 20.0, 50.0}) {
      bool used = false;
      const double error = worst_series(q, rs, 4.3, used);
      if (!used) {
        std::cout << "q " << q << " rs " << rs << ": Gaussians (series too long)\n";
        EXPECT_LT(q * rs, 6.0) << "the series should serve Table 2's priors at q " << q;
        continue;
      }
      EXPECT_LT(error, 1e-11) << q << " " << rs;
      std::cout << "q " << q << " rs " << rs << ": series error " << error << "\n";
    }
  }
}

TEST(NfwSeries, DivergenceIsTwiceTheConvergenceAndCurlFree) {
  // Independent of the quadrature: alpha = grad psi, so div alpha = 2 kappa and curl alpha = 0.
  const double cx = 0.02, cy = -0.03, q = 0.6, rs = 12.0;
  const NfwElliptical nfw(cx, cy, q, -40.0, 0.2, rs, DecompositionSettings::nfw_window({}, rs, 5.0), 5.0);
  ASSERT_TRUE(nfw.uses_series());
  auto alpha = [&](double x, double y) {
    double ax = 0, ay = 0;
    nfw.add_deflections(&x, &y, 1, &ax, &ay);
    return std::pair{ax, ay};
  };
  for (const auto& [px, py] : testing::oracle_points(12)) {
    if (std::hypot(px, py) > 4.5) continue;
    const double x = cx + px, y = cy + py, h = 1e-3 * std::hypot(px, py);
    auto d = [&](int axis, int component) {
      auto at = [&](double t) {
        const auto [ax, ay] = axis == 0 ? alpha(x + t, y) : alpha(x, y + t);
        return component == 0 ? ax : ay;
      };
      return (-at(2 * h) + 8 * at(h) - 8 * at(-h) + at(-2 * h)) / (12 * h);
    };
    double kappa = 0;
    nfw.add_convergence(&x, &y, 1, &kappa);
    EXPECT_NEAR(d(0, 0) + d(1, 1), 2.0 * kappa, 1e-8 * kappa) << px << " " << py;
    EXPECT_NEAR(d(0, 1), d(1, 0), 1e-8 * kappa) << px << " " << py;
  }
}

TEST(NfwSeries, OutsideTheWindowFallsBackToGaussians) {
  const double q = 0.7, rs = 15.0, window = 2.0;
  const NfwElliptical nfw(0.0, 0.0, q, 10.0, 0.1, rs, DecompositionSettings::nfw({}, rs), window,
                          DecompositionSettings::nfw_window({}, rs, window));
  ASSERT_TRUE(nfw.uses_series());
  const NfwRadial radial(0.1, rs);
  auto kappa_xi = [&](double xi) { return radial.value(xi); };
  // One ray far outside the window in a block of rays inside it: the block goes by the paper's
  // 30 Gaussians (~1e-3), not the windowed ones; the series alone would diverge beyond X = 1.
  std::vector<double> xs(100, 0.5), ys(100, 0.3), ax(100, 0.0), ay(100, 0.0);
  xs[70] = 30.0;
  nfw.add_deflections(xs.data(), ys.data(), xs.size(), ax.data(), ay.data());
  const auto [ox, oy] = testing::keeton_deflection(kappa_xi, 0.0, 0.0, q, 10.0, 30.0, 0.3, 1e-10);
  EXPECT_TRUE(std::isfinite(ax[70]) && std::isfinite(ay[70]));
  EXPECT_LT(std::hypot(ax[70] - ox, ay[70] - oy), 3e-3 * std::hypot(ox, oy));
  // The first block's rays (0-63) still come from the series (exact), the second's (64-99)
  // from the Gaussians (~1e-3 inside the window).
  const auto [ix, iy] = testing::keeton_deflection(kappa_xi, 0.0, 0.0, q, 10.0, 0.5, 0.3, 1e-13);
  EXPECT_NEAR(ax[10], ix, 1e-12 * std::hypot(ix, iy));
  EXPECT_NEAR(ay[10], iy, 1e-12 * std::hypot(ix, iy));
  EXPECT_NEAR(ax[99], ix, 3e-3 * std::hypot(ix, iy));
  EXPECT_NEAR(ay[99], iy, 3e-3 * std::hypot(ix, iy));
}

TEST(NfwSeries, LazyGaussiansAreBuiltOnceUnderConcurrentCalls) {
  // The likelihood's profiles are shared by the sampler's threads: the first ray outside the
  // window builds the Gaussians once (std::call_once), and every thread sees the same numbers.
  const double rs = 12.0, window = 2.0;
  const NfwElliptical nfw(0.0, 0.0, 0.75, 25.0, 0.1, rs, DecompositionSettings::nfw({}, rs), window);
  ASSERT_TRUE(nfw.uses_series());
  std::vector<double> xs, ys;
  for (int i = 0; i < 300; ++i) {
    xs.push_back(0.1 * i - 5.0);  // through the window and beyond it
    ys.push_back(0.3 - 0.002 * i);
  }
  std::vector<std::vector<double>> ax(4, std::vector<double>(xs.size(), 0.0)), ay = ax;
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] { nfw.add_deflections(xs.data(), ys.data(), xs.size(), ax[t].data(), ay[t].data()); });
  }
  for (auto& thread : threads) thread.join();
  for (int t = 1; t < 4; ++t) {
    EXPECT_EQ(ax[t], ax[0]);
    EXPECT_EQ(ay[t], ay[0]);
  }
}

TEST(NfwSeries, RegistryUsesTheSeriesWithAWindow) {
  const auto spec = parse_profile_spec(io::JsonNode(io::parse_json(R"({"type": "nfw", "centre": [0.03, 0.0],
      "q": 0.8, "phi": 10, "kappa_s": 0.05, "scale_radius": 20})", "nfw.json")));
  profiles::ProfileContext windowed, whole;
  windowed.deflection_window = 4.0;
  const auto near = make_mass_profile(spec, windowed), everywhere = make_mass_profile(spec, whole);
  EXPECT_TRUE(dynamic_cast<const NfwElliptical&>(*near).uses_series());
  EXPECT_FALSE(dynamic_cast<const NfwElliptical&>(*everywhere).uses_series());
  // The paper's 30 Gaussians agree to their own accuracy (~1e-3).
  expect_same_deflection_at_one_point(*near, *everywhere, 3e-3);
}

}  // namespace
}  // namespace sublens::profiles
