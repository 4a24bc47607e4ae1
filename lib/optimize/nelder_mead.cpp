#include "optimize/nelder_mead.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace sublens::optimize {

namespace {

// The simplex lives in angles z, the cube in x = (1 - cos z) / 2 (Box 1966, Comput. J. 9, 67):
// every z is inside the cube, and the faces are no walls. Clamping trial points onto a face
// instead flattens the simplex into it, and a simplex that has lost a dimension cannot leave
// the face again (a 2-D bowl whose minimum lay 0.005 inside a face ended on the face at
// f = 0.25 instead of 0; mirroring the points back in trapped it as well).
double cube_of(double z) { return 0.5 * (1.0 - std::cos(z)); }
double angle_of(double x) { return std::acos(std::clamp(1.0 - 2.0 * x, -1.0, 1.0)); }

std::vector<double> cube_of(const std::vector<double>& z) {
  std::vector<double> x(z.size());
  for (std::size_t i = 0; i < z.size(); ++i) x[i] = cube_of(z[i]);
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
  auto evaluate = [&](const std::vector<double>& z) {
    ++result.calls;
    const double value = f(cube_of(z));
    return std::isnan(value) ? std::numeric_limits<double>::infinity() : value;
  };
  // A cube step dx is the angle step dx / (dx/dz), dx/dz = sin(z) / 2, at most 1 radian
  // (at a face dx/dz vanishes).
  std::vector<double> angle_step(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double z = angle_of(start[i]);
    angle_step[i] = std::min(1.0, step[i] / std::max(0.5 * std::sin(z), 1e-12));
  }
  std::vector<std::vector<double>> simplex;
  std::vector<double> values(n + 1);
  // The simplex of `origin` (value f_origin) and one vertex per coordinate a step away.
  auto build_simplex = [&](const std::vector<double>& origin, double f_origin) {
    simplex.assign(n + 1, origin);
    values[0] = f_origin;
    for (std::size_t i = 0; i < n; ++i) {
      double& v = simplex[i + 1][i];
      v = v + angle_step[i] <= M_PI ? v + angle_step[i] : v - angle_step[i];
      values[i + 1] = evaluate(simplex[i + 1]);
    }
  };
  {
    std::vector<double> origin(n);
    for (std::size_t i = 0; i < n; ++i) origin[i] = angle_of(start[i]);
    build_simplex(origin, evaluate(origin));
  }
  double f_at_last_start = std::numeric_limits<double>::infinity();
  std::vector<std::size_t> order(n + 1);
  while (result.calls < settings.max_calls) {
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return values[a] < values[b]; });
    const std::size_t best = order.front(), worst = order.back(), second = order[n - 1];
    if (std::isfinite(values[worst]) && values[worst] - values[best] < settings.f_tolerance) {
      result.converged = true;
      const bool gained = !(f_at_last_start - values[best] < settings.restart_gain);
      if (settings.restart_gain < 0 || !gained || result.calls + static_cast<std::int64_t>(n) >= settings.max_calls) {
        break;
      }
      f_at_last_start = values[best];
      ++result.restarts;
      result.converged = false;
      const std::vector<double> origin = simplex[best];
      build_simplex(origin, values[best]);
      continue;
    }
    std::vector<double> centroid(n, 0.0);
    for (std::size_t k = 0; k < n; ++k) {
      for (std::size_t i = 0; i < n; ++i) centroid[i] += simplex[order[k]][i] / dn;
    }
    auto along = [&](double t) {
      std::vector<double> x(n);
      for (std::size_t i = 0; i < n; ++i) x[i] = centroid[i] + t * (simplex[worst][i] - centroid[i]);
      return x;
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
  result.x = cube_of(simplex[best]);
  result.f = values[best];
  return result;
}

}  // namespace sublens::optimize
