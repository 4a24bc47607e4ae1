#include "inversion/scan.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "core/error.hpp"

namespace sublens::inversion {

double scan_roughness(std::span<const double> v) {
  if (v.size() < 3)
    throw core::InputError(core::Location{"scan", "values"},
                           "a roughness needs at least 3 scan points",
                           std::to_string(v.size()), ">= 3");
  double sum = 0;
  for (std::size_t k = 1; k + 1 < v.size(); ++k) {
    const double d2 = v[k + 1] - 2.0 * v[k] + v[k - 1];
    sum += d2 * d2;
  }
  return std::sqrt(sum / static_cast<double>(v.size() - 2));
}

double scan_median_roughness(std::span<const double> v) {
  if (v.size() < 3)
    throw core::InputError(core::Location{"scan", "values"},
                           "a roughness needs at least 3 scan points",
                           std::to_string(v.size()), ">= 3");
  std::vector<double> magnitude;
  for (std::size_t k = 1; k + 1 < v.size(); ++k) magnitude.push_back(std::abs(v[k + 1] - 2.0 * v[k] + v[k - 1]));
  const std::size_t middle = magnitude.size() / 2;
  std::nth_element(magnitude.begin(), magnitude.begin() + static_cast<std::ptrdiff_t>(middle), magnitude.end());
  if (magnitude.size() % 2 == 1) return magnitude[middle];
  const double upper = magnitude[middle];
  return 0.5 * (upper + *std::max_element(magnitude.begin(), magnitude.begin() + static_cast<std::ptrdiff_t>(middle)));
}

}  // namespace sublens::inversion
