// The optimisers' shared test problem: a correlated 12-D quadratic bowl in the unit cube,
// minimum 0 at centre[i] = 0.3 + 0.03 i (inside the cube), with a record of any trial point
// outside the cube.
#pragma once

#include <vector>

namespace sublens::testing {

struct CorrelatedBowl {
  int n = 12;
  std::vector<double> centre;
  bool left_cube = false;
  CorrelatedBowl() : centre(12) {
    for (int i = 0; i < n; ++i) centre[i] = 0.3 + 0.03 * i;
  }
  double operator()(const std::vector<double>& x) {
    double sum = 0, mean = 0;
    for (int i = 0; i < n; ++i) {
      left_cube = left_cube || x[i] < 0.0 || x[i] > 1.0;
      mean += (x[i] - centre[i]) / n;
    }
    for (int i = 0; i < n; ++i) sum += (x[i] - centre[i]) * (x[i] - centre[i]) * (1.0 + i) * 100.0;
    return sum + 5000.0 * mean * mean;
  }
};

}  // namespace sublens::testing
