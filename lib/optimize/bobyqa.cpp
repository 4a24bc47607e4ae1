#include "optimize/bobyqa.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <nlopt.hpp>

namespace sublens::optimize {

BobyqaResult bobyqa_unit_cube(const std::function<double(const std::vector<double>&)>& f,
                              std::vector<double> start, const std::vector<double>& step,
                              const BobyqaSettings& settings) {
  const std::size_t n = start.size();
  BobyqaResult result;
  double worst_finite = -std::numeric_limits<double>::infinity();
  double best = std::numeric_limits<double>::infinity();
  std::vector<double> best_x = start;
  std::function<double(const std::vector<double>&)> objective = [&](const std::vector<double>& x) {
    ++result.calls;
    double value = f(x);
    if (std::isfinite(value)) {
      worst_finite = std::max(worst_finite, value);
      if (value < best) best = value, best_x = x;
      return value;
    }
    // A wall a little above anything seen keeps the quadratic model finite.
    return std::isfinite(worst_finite) ? worst_finite + 1e3 + std::abs(worst_finite) * 1e-6 : 1e300;
  };
  for (double& x : start) x = std::clamp(x, 0.0, 1.0);
  if (n == 0) {
    result.x = start;
    result.f = f(start);
    result.calls = 1;
    result.converged = true;
    return result;
  }
  std::vector<double> initial_step(n);
  for (std::size_t i = 0; i < n; ++i) initial_step[i] = std::max(step[i], 1e-9);
  std::vector<double> origin = start;
  double f_at_last_start = std::numeric_limits<double>::infinity();
  while (true) {
    const std::int64_t remaining = settings.max_calls - result.calls;
    if (remaining < 2 * static_cast<std::int64_t>(n) + 2) break;
    nlopt::opt opt(nlopt::LN_BOBYQA, static_cast<unsigned>(n));
    opt.set_lower_bounds(std::vector<double>(n, 0.0));
    opt.set_upper_bounds(std::vector<double>(n, 1.0));
    // BOBYQA's first interpolation points must lie inside the bounds: a step of at most half
    // the distance to the farther face.
    std::vector<double> run_step(n);
    for (std::size_t i = 0; i < n; ++i) run_step[i] = std::min(initial_step[i], 0.5 * std::max(origin[i], 1.0 - origin[i]));
    opt.set_initial_step(run_step);
    opt.set_maxeval(static_cast<int>(remaining));
    if (settings.f_tolerance > 0) opt.set_ftol_abs(settings.f_tolerance);
    opt.set_xtol_abs(settings.x_tolerance);
    opt.set_min_objective(
        [](const std::vector<double>& x, std::vector<double>&, void* data) {
          return (*static_cast<std::function<double(const std::vector<double>&)>*>(data))(x);
        },
        &objective);
    std::vector<double> x = origin;
    double minimum = 0.0;
    try {
      const nlopt::result code = opt.optimize(x, minimum);
      result.converged = code == nlopt::FTOL_REACHED || code == nlopt::XTOL_REACHED || code == nlopt::SUCCESS;
      result.stop = code == nlopt::MAXEVAL_REACHED ? "max_calls"
                    : code == nlopt::FTOL_REACHED  ? "f_tolerance"
                    : code == nlopt::XTOL_REACHED  ? "x_tolerance"
                                                   : "nlopt code " + std::to_string(int(code));
    } catch (const nlopt::roundoff_limited&) {
      result.converged = true;  // no further progress possible at double precision
      result.stop = "roundoff_limited";
    } catch (const std::exception& error) {
      result.converged = false;
      result.stop = std::string("nlopt: ") + error.what();
      break;
    }
    if (!result.converged || settings.restart_gain < 0 || !(f_at_last_start - best >= settings.restart_gain)) break;
    f_at_last_start = best;
    origin = best_x;
    ++result.restarts;
  }
  result.x = best_x;
  result.f = best;
  return result;
}

}  // namespace sublens::optimize
