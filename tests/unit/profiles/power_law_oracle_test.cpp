// The Keeton quadrature oracle (tests/unit/support/keeton_quadrature.hpp) checked on its own,
// against truths that involve no code under test: closed forms (uniform homoeoidal sheet,
// circular Gaussian) and the independent scipy quadratures and lenstronomy values stored in
// reference/epl.json and reference/gaussian_ellipse_kappa.json (circularised radius, in
// lenstronomy's own parameters, so the oracle's radius conventions are exercised too).
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "io/json.hpp"
#include "support/keeton_quadrature.hpp"
#include "support/test_support.hpp"

namespace sublens::testing {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(KeetonOracle, UniformSheetInsideHomoeoidsIsExact) {
  // kappa = k0 summed in homoeoids: alpha' = 2 k0/(1+q) (q x', y') (interior of a uniform
  // ellipse). The radius convention must not matter for a constant.
  for (double q : {0.25, 0.6, 1.0}) {
    for (auto convention : {RadiusConvention::kMajorAxis, RadiusConvention::kMinorAxis,
                            RadiusConvention::kCircularised}) {
      const auto a = keeton_frame_deflection([](double) { return 0.7; }, convention, q, 0.8, -0.3);
      EXPECT_TRUE(IsClose(a.alpha_x, 2 * 0.7 / (1 + q) * q * 0.8, 1e-14));
      EXPECT_TRUE(IsClose(a.alpha_y, 2 * 0.7 / (1 + q) * -0.3, 1e-14));
    }
  }
}

TEST(KeetonOracle, CircularGaussianClosedForm) {
  // q = 1, kappa = exp(-r^2/2): alpha = 2 (1 - exp(-r^2/2)) / r^2 (x, y).
  for (double r : {0.01, 0.3, 1.0, 4.0}) {
    const double x = r * std::cos(0.4), y = r * std::sin(0.4);
    const auto a = keeton_frame_deflection([](double s) { return std::exp(-0.5 * s * s); },
                                           RadiusConvention::kMajorAxis, 1.0, x, y);
    const double scale = -2.0 * std::expm1(-0.5 * r * r) / (r * r);
    EXPECT_TRUE(IsClose(a.alpha_x, scale * x, 1e-14));
    EXPECT_TRUE(IsClose(a.alpha_y, scale * y, 1e-14));
  }
}

// lenstronomy (e1, e2) -> q, phi in degrees.
void lenstronomy_axis_ratio(double e1, double e2, double& q, double& phi_degrees) {
  const double e = std::hypot(e1, e2);
  q = (1 - e) / (1 + e);
  phi_degrees = 0.5 * std::atan2(e2, e1) * 180.0 / kPi;
}

double reference_error(const std::string& file) {
  const auto document = io::read_json(shared_reference(file));
  const auto& points = document.root["points"];
  double worst = 0;
  for (const auto& c : document.root["cases"]) {
    const auto& kw = c["kwargs"];
    double q, phi;
    lenstronomy_axis_ratio(kw["e1"].get<double>(), kw["e2"].get<double>(), q, phi);
    const double cx = kw["center_x"].get<double>(), cy = kw["center_y"].get<double>();
    std::function<double(double)> kappa;
    if (kw.contains("gamma")) {
      // lenstronomy EPL: kappa = (3-gamma)/2 (thetaE / R_circ)^(gamma-1).
      const double theta = kw["theta_E"].get<double>(), t = kw["gamma"].get<double>() - 1;
      kappa = [=](double r) { return 0.5 * (2 - t) * std::pow(theta / r, t); };
    } else {
      // lenstronomy GAUSSIAN_ELLIPSE_KAPPA: amp/(2 pi sigma^2) exp(-R_circ^2/(2 sigma^2)).
      const double amp = kw["amp"].get<double>(), sigma = kw["sigma"].get<double>();
      kappa = [=](double r) {
        return amp / (2 * kPi * sigma * sigma) * std::exp(-0.5 * r * r / (sigma * sigma));
      };
    }
    const auto& truth = c["quadrature_reference"];
    for (std::size_t i = 0; i < points["x"].size(); ++i) {
      const auto a = keeton_deflection(kappa, RadiusConvention::kCircularised, cx, cy, q, phi,
                                       points["x"][i].get<double>(), points["y"][i].get<double>());
      const double tx = truth["alpha_x"][i].get<double>(), ty = truth["alpha_y"][i].get<double>();
      const double err = std::hypot(a.alpha_x - tx, a.alpha_y - ty) / std::hypot(tx, ty);
      worst = testing::worst_of(worst, err);
    }
  }
  return worst;
}

TEST(KeetonOracle, AgreesWithStoredScipyQuadratures) {
  const double epl = reference_error("epl.json");
  const double gaussian = reference_error("gaussian_ellipse_kappa.json");
  EXPECT_LT(epl, 1e-12);
  EXPECT_LT(gaussian, 1e-12);
  std::printf("[ measured ] Keeton oracle vs stored scipy quadrature: EPL %.2e, Gaussian %.2e\n",
              epl, gaussian);
}

}  // namespace
}  // namespace sublens::testing
