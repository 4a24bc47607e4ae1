// The scan roughness statistics against sequences with known second differences.
#include "inversion/scan.hpp"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "core/error.hpp"

namespace sublens::inversion {
namespace {

// A parabola a k^2 has every second difference 2a; one step of height J at k = 10 adds +J and
// -J to the two second differences beside it. The RMS takes the jump in, the median does not.
TEST(InversionScan, MedianRoughnessIgnoresAFewJumpsThatTheRmsTakesIn) {
  const double a = 0.6, jump = 50.0;
  std::vector<double> smooth, jumping;
  for (int k = 0; k < 21; ++k) {
    smooth.push_back(a * k * k);
    jumping.push_back(a * k * k + (k >= 10 ? jump : 0.0));
  }
  EXPECT_NEAR(scan_roughness(smooth), 2 * a, 1e-9);
  EXPECT_NEAR(scan_median_roughness(smooth), 2 * a, 1e-9);
  // 19 interior points: 17 of 2a, one of 2a + J, one of 2a - J.
  const double rms = std::sqrt((17 * 4 * a * a + (2 * a + jump) * (2 * a + jump) + (2 * a - jump) * (2 * a - jump)) / 19);
  EXPECT_NEAR(scan_roughness(jumping), rms, 1e-9);
  EXPECT_NEAR(scan_median_roughness(jumping), 2 * a, 1e-9);
  // An even count of interior points: the mean of the two middle magnitudes.
  const std::vector<double> four_interior = {0, 1, 0, 3, 0, -5};  // |d2|: 2, 4, 6, 2
  EXPECT_DOUBLE_EQ(scan_median_roughness(four_interior), 3.0);
  EXPECT_THROW(scan_median_roughness(std::vector<double>{1.0, 2.0}), core::InputError);
}

}  // namespace
}  // namespace sublens::inversion
