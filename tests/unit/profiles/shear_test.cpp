// shear against lenstronomy's SHEAR and SHEAR_GAMMA_PSI numbers (reference/shear.json,
// conventions converted here), its own potential by finite differences, zero convergence.
#include "profiles/shear.hpp"

#include <cmath>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "io/json.hpp"
#include "support/test_support.hpp"

namespace sublens::profiles {
namespace {

TEST(ShearReference, MatchesLenstronomyBothParameterisations) {
  const auto document = io::read_json(testing::shared_reference("shear.json"));
  std::vector<double> x, y;
  for (const auto& v : document.root["points"]["x"]) x.push_back(v.get<double>());
  for (const auto& v : document.root["points"]["y"]) y.push_back(v.get<double>());
  int cases = 0;
  for (const auto& c : document.root["cases"]) {
    const auto& kw = c["kwargs"];
    double g1, g2;
    if (kw.contains("gamma1")) {
      g1 = kw["gamma1"].get<double>();
      g2 = kw["gamma2"].get<double>();
    } else {
      // SHEAR_GAMMA_PSI: gamma_ext, psi_ext (radians): g1 = gamma cos 2psi, g2 = gamma sin 2psi.
      const double gamma = kw["gamma_ext"].get<double>(), psi = kw["psi_ext"].get<double>();
      g1 = gamma * std::cos(2 * psi);
      g2 = gamma * std::sin(2 * psi);
    }
    const Shear shear(g1, g2);
    std::vector<double> ax(x.size(), 0.0), ay(x.size(), 0.0), kappa(x.size(), 0.0),
        psi(x.size(), 0.0);
    shear.add_deflections(x.data(), y.data(), x.size(), ax.data(), ay.data());
    shear.add_convergence(x.data(), y.data(), x.size(), kappa.data());
    ASSERT_TRUE(shear.add_potential(x.data(), y.data(), x.size(), psi.data()));
    const auto& ref = c["lenstronomy"];
    for (std::size_t i = 0; i < x.size(); ++i) {
      EXPECT_TRUE(testing::IsClose(ax[i], ref["alpha_x"][i].get<double>(), 1e-13, 1e-16));
      EXPECT_TRUE(testing::IsClose(ay[i], ref["alpha_y"][i].get<double>(), 1e-13, 1e-16));
      EXPECT_TRUE(testing::IsClose(psi[i], ref["potential"][i].get<double>(), 1e-13, 1e-17));
      EXPECT_EQ(kappa[i], ref["kappa"][i].get<double>());
      // The shear of our deflection field (its Jacobian by central differences, exact up to
      // rounding for a linear field): gamma1 = (d ax/dx - d ay/dy) / 2, gamma2 = d ax/dy.
      const double h = 1e-3;
      auto deflection = [&](double px, double py) {
        double dx = 0, dy = 0;
        shear.add_deflections(&px, &py, 1, &dx, &dy);
        return std::pair<double, double>{dx, dy};
      };
      const auto [xp_x, xp_y] = deflection(x[i] + h, y[i]);
      const auto [xm_x, xm_y] = deflection(x[i] - h, y[i]);
      const auto [yp_x, yp_y] = deflection(x[i], y[i] + h);
      const auto [ym_x, ym_y] = deflection(x[i], y[i] - h);
      const double dax_dx = (xp_x - xm_x) / (2 * h), day_dy = (yp_y - ym_y) / (2 * h);
      const double dax_dy = (yp_x - ym_x) / (2 * h), day_dx = (xp_y - xm_y) / (2 * h);
      EXPECT_NEAR(0.5 * (dax_dx - day_dy), ref["gamma1"][i].get<double>(), 1e-10);
      EXPECT_NEAR(dax_dy, ref["gamma2"][i].get<double>(), 1e-10);
      EXPECT_NEAR(day_dx, ref["gamma2"][i].get<double>(), 1e-10);
    }
    ++cases;
  }
  EXPECT_EQ(cases, 4);
}

TEST(ShearDerivatives, GradientOfPotentialIsAlphaAndAngleStretches) {
  const Shear shear(0.07, -0.04);
  for (double x : {-1.3, 0.2, 2.0}) {
    for (double y : {-0.7, 0.0, 1.1}) {
      auto psi = [&](double px, double py) {
        double p = 0;
        shear.add_potential(&px, &py, 1, &p);
        return p;
      };
      const double h = 1e-3;
      double ax = 0, ay = 0;
      shear.add_deflections(&x, &y, 1, &ax, &ay);
      // psi is quadratic, so the central difference is exact up to rounding.
      EXPECT_NEAR((psi(x + h, y) - psi(x - h, y)) / (2 * h), ax, 1e-12);
      EXPECT_NEAR((psi(x, y + h) - psi(x, y - h)) / (2 * h), ay, 1e-12);
    }
  }
  EXPECT_NEAR(shear.magnitude(), std::hypot(0.07, 0.04), 1e-16);
  // Along the shear angle a ray is deflected outward by +gamma r (images stretched there).
  const double phi = shear.angle_degrees() * 3.14159265358979323846 / 180.0;
  double x = std::cos(phi), y = std::sin(phi), ax = 0, ay = 0;
  shear.add_deflections(&x, &y, 1, &ax, &ay);
  EXPECT_NEAR(ax, shear.magnitude() * x, 1e-15);
  EXPECT_NEAR(ay, shear.magnitude() * y, 1e-15);
}

}  // namespace
}  // namespace sublens::profiles
