#include "optimize/nelder_mead.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace sublens::optimize {

namespace {

std::vector<double> clamped(std::vector<double> x) {
  for (double& v : x) v = std::clamp(v, 0.0, 1.0);
  return x;
}

}  // namespace

NelderMeadResult nelder_mead_unit_cube(const std::function<double(const std::vector<double>&)>& f,
                                       std::vector<double> start, const std::vector<double>& step,
                                       const NelderMeadSettings& settings) {
  const std::size_t n = start.size();
  const double dn = static_cast<double>(std::max<std::size_t>(n, 1));
  const double reflect = 1.0, expand = 1.0 + 2.0 / dn, contract = 0.75 - 0.5 / dn, shrink = 1.0 - 1.0 / dn;
  NelderMeadResult result;
  auto evaluate = [&](const std::vector<double>& x) {
    ++result.calls;
    const double value = f(x);
    return std::isnan(value) ? std::numeric_limits<double>::infinity() : value;
  };
  std::vector<std::vector<double>> simplex(n + 1, clamped(start));
  for (std::size_t i = 0; i < n; ++i) {
    double& v = simplex[i + 1][i];
    v = v + step[i] <= 1.0 ? v + step[i] : v - step[i];
    v = std::clamp(v, 0.0, 1.0);
  }
  std::vector<double> values(n + 1);
  for (std::size_t i = 0; i <= n; ++i) values[i] = evaluate(simplex[i]);
  std::vector<std::size_t> order(n + 1);
  while (result.calls < settings.max_calls) {
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return values[a] < values[b]; });
    const std::size_t best = order.front(), worst = order.back(), second = order[n - 1];
    if (std::isfinite(values[worst]) && values[worst] - values[best] < settings.f_tolerance) {
      result.converged = true;
      break;
    }
    std::vector<double> centroid(n, 0.0);
    for (std::size_t k = 0; k < n; ++k) {
      for (std::size_t i = 0; i < n; ++i) centroid[i] += simplex[order[k]][i] / dn;
    }
    auto along = [&](double t) {
      std::vector<double> x(n);
      for (std::size_t i = 0; i < n; ++i) x[i] = centroid[i] + t * (simplex[worst][i] - centroid[i]);
      return clamped(std::move(x));
    };
    const std::vector<double> reflected = along(-reflect);
    const double f_reflected = evaluate(reflected);
    if (f_reflected < values[best]) {
      const std::vector<double> expanded = along(-reflect * expand);
      const double f_expanded = evaluate(expanded);
      if (f_expanded < f_reflected) {
        simplex[worst] = expanded, values[worst] = f_expanded;
      } else {
        simplex[worst] = reflected, values[worst] = f_reflected;
      }
      continue;
    }
    if (f_reflected < values[second]) {
      simplex[worst] = reflected, values[worst] = f_reflected;
      continue;
    }
    // Contraction: outside when the reflection beat the worst, inside otherwise.
    const bool outside = f_reflected < values[worst];
    const std::vector<double> contracted = along(outside ? -reflect * contract : contract);
    const double f_contracted = evaluate(contracted);
    if (f_contracted < (outside ? f_reflected : values[worst])) {
      simplex[worst] = contracted, values[worst] = f_contracted;
      continue;
    }
    for (std::size_t k = 1; k <= n; ++k) {
      auto& x = simplex[order[k]];
      for (std::size_t i = 0; i < n; ++i) x[i] = simplex[best][i] + shrink * (x[i] - simplex[best][i]);
      values[order[k]] = evaluate(x);
    }
  }
  const std::size_t best =
      static_cast<std::size_t>(std::min_element(values.begin(), values.end()) - values.begin());
  result.x = simplex[best];
  result.f = values[best];
  return result;
}

}  // namespace sublens::optimize
