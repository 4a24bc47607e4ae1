// The lens-equation solver against analytic lenses: the singular isothermal sphere's two images
// (theta = beta +- theta_E, mu = |theta| / (|theta| - theta_E)), the four images of an
// isothermal sphere in external shear with their analytic magnifications, and the odd image
// count of a cored lens, whose demagnified central image the magnification floor drops.
#include <cmath>

#include <gtest/gtest.h>

#include "core/error.hpp"
#include "lensing/image_positions.hpp"

namespace sublens::lensing {
namespace {

// alpha of an isothermal sphere of Einstein radius b with core radius rc (rc = 0: singular),
// alpha(r) = b (sqrt(r^2 + rc^2) - rc) / r radially, plus an external shear gamma along x.
DeflectionFunction isothermal(double b, double rc, double gamma) {
  return [=](const double* x, const double* y, std::size_t n, double* ax, double* ay) {
    for (std::size_t k = 0; k < n; ++k) {
      const double r = std::hypot(x[k], y[k]);
      const double radial = b * (std::sqrt(r * r + rc * rc) - rc) / r;
      ax[k] = radial * x[k] / r + gamma * x[k];
      ay[k] = radial * y[k] / r - gamma * y[k];
    }
  };
}

// 1 / det A of the singular isothermal sphere in shear: psi = b r + gamma (x^2 - y^2) / 2.
double isothermal_shear_magnification(double b, double gamma, double x, double y) {
  const double r = std::hypot(x, y), r3 = r * r * r;
  const double psi_xx = b * y * y / r3 + gamma, psi_yy = b * x * x / r3 - gamma, psi_xy = -b * x * y / r3;
  return 1.0 / ((1 - psi_xx) * (1 - psi_yy) - psi_xy * psi_xy);
}

TEST(ImagePositions, SingularIsothermalSphereHasItsTwoAnalyticImages) {
  ImagePositionSettings settings;
  settings.centre_x = 0.0013;  // no node on the singular centre
  const auto images = image_positions(isothermal(1.0, 0.0, 0.0), 0.3, 0.0, settings);
  ASSERT_EQ(images.size(), 2u);
  // Brightest first: the minimum at beta + theta_E, then the saddle at beta - theta_E.
  EXPECT_NEAR(images[0].x, 1.3, 1e-6);
  EXPECT_NEAR(images[0].y, 0.0, 1e-6);
  EXPECT_NEAR(images[0].magnification, 1.3 / 0.3, 1e-4);
  EXPECT_NEAR(images[1].x, -0.7, 1e-6);
  EXPECT_NEAR(images[1].y, 0.0, 1e-6);
  EXPECT_NEAR(images[1].magnification, 0.7 / (0.7 - 1.0), 1e-4);
  for (const auto& image : images) EXPECT_LT(image.source_residual, settings.tolerance);
}

TEST(ImagePositions, IsothermalSphereInShearHasFourImagesSolvingTheLensEquation) {
  const double b = 1.0, gamma = 0.1, sx = 0.02, sy = 0.01;
  ImagePositionSettings settings;
  settings.centre_x = 0.0013;
  const DeflectionFunction alpha = isothermal(b, 0.0, gamma);
  const auto images = image_positions(alpha, sx, sy, settings);
  ASSERT_EQ(images.size(), 4u);
  double parity = 0;
  for (const auto& image : images) {
    double ax, ay;
    alpha(&image.x, &image.y, 1, &ax, &ay);
    EXPECT_NEAR(image.x - ax, sx, 1e-6);
    EXPECT_NEAR(image.y - ay, sy, 1e-6);
    const double mu = isothermal_shear_magnification(b, gamma, image.x, image.y);
    EXPECT_NEAR(image.magnification, mu, 1e-4 * std::abs(mu));
    parity += image.magnification > 0 ? 1 : -1;
  }
  EXPECT_EQ(parity, 0);  // two minima, two saddles (a quad of a singular lens)
}

TEST(ImagePositions, CoredLensHasAnOddNumberOfImagesAndTheFloorDropsTheCentralOne) {
  ImagePositionSettings settings;
  settings.min_abs_magnification = 0;
  const DeflectionFunction alpha = isothermal(1.0, 0.05, 0.0);
  const auto all = image_positions(alpha, 0.3, 0.0, settings);
  ASSERT_EQ(all.size(), 3u);
  const auto& central = all.back();  // sorted by |mu|
  EXPECT_LT(std::abs(central.x), 0.05);
  EXPECT_LT(std::abs(central.magnification), 0.1);
  settings.min_abs_magnification = 0.1;
  EXPECT_EQ(image_positions(alpha, 0.3, 0.0, settings).size(), 2u);
}

TEST(ImagePositions, SourceOutsideTheCausticHasOneImage) {
  ImagePositionSettings settings;
  settings.centre_x = 0.0013;
  const auto images = image_positions(isothermal(1.0, 0.0, 0.0), 1.5, 0.0, settings);
  ASSERT_EQ(images.size(), 1u);
  EXPECT_NEAR(images[0].x, 2.5, 1e-6);
}

TEST(ImagePositions, SettingsWithoutAGridAreRefused) {
  ImagePositionSettings settings;
  settings.spacing = 0;
  EXPECT_THROW(image_positions(isothermal(1.0, 0.0, 0.0), 0.3, 0.0, settings), core::InputError);
  settings.spacing = 1e-4;  // 60 001 nodes per side
  EXPECT_THROW(image_positions(isothermal(1.0, 0.0, 0.0), 0.3, 0.0, settings), core::InputError);
}

}  // namespace
}  // namespace sublens::lensing
