#include "inversion/scan.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "core/error.hpp"

namespace sublens::inversion {

namespace {

// ln Z[k+1] - 2 ln Z[k] + ln Z[k-1] over the interior points; InputError below 3 values.
std::vector<double> second_differences(std::span<const double> v) {
  if (v.size() < 3)
    throw core::InputError(core::Location{"scan", "values"},
                           "a roughness needs at least 3 scan points",
                           std::to_string(v.size()), ">= 3");
  std::vector<double> d2;
  for (std::size_t k = 1; k + 1 < v.size(); ++k) d2.push_back(v[k + 1] - 2.0 * v[k] + v[k - 1]);
  return d2;
}

}  // namespace

double scan_roughness(std::span<const double> v) {
  double sum = 0;
  for (double d2 : second_differences(v)) sum += d2 * d2;
  return std::sqrt(sum / static_cast<double>(v.size() - 2));
}

double scan_median_roughness(std::span<const double> v) {
  std::vector<double> magnitude = second_differences(v);
  for (double& d2 : magnitude) d2 = std::abs(d2);
  std::sort(magnitude.begin(), magnitude.end());
  const std::size_t n = magnitude.size();
  return n % 2 ? magnitude[n / 2] : 0.5 * (magnitude[n / 2 - 1] + magnitude[n / 2]);
}

}  // namespace sublens::inversion
