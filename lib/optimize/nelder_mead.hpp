// Bounded Nelder-Mead minimisation in the unit cube (Nelder & Mead 1965; the dimension-
// adaptive coefficients of Gao & Han 2012, Comput. Optim. Appl. 51, 259: reflection 1,
// expansion 1 + 2/n, contraction 0.75 - 1/(2n), shrink 1 - 1/n, which keep the simplex from
// collapsing in 10-30 dimensions). Points are clamped to [0, 1]^n, so any prior transform
// from the unit cube keeps every trial inside the prior.
//
// Used to polish a nested-sampling run's best point: ΔL = max ln L(cell) - max ln L(baseline)
// is a difference of maxima, and 50 live points in 21 parameters leave the sampler's best
// tens of nats below the true maximum (measured on a full-size grid cell).
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

namespace sublens::optimize {

struct NelderMeadSettings {
  std::int64_t max_calls = 2000;
  double f_tolerance = 1e-3;  // a simplex has converged when max f - min f falls below this
  // A converged simplex is restarted around its best vertex with the initial steps while calls
  // remain, until a restart gains less than this. In 10-30 dimensions the simplex collapses
  // onto a subspace and "converges" far from the minimum (a full-size eBPL baseline stopped
  // after 2,303 of 5,000 calls, 150-200 nats below maxima its grid cells reached); restarting
  // is the standard remedy (Kelley 1999, SIAM J. Optim. 10, 43). Negative: no restarts.
  double restart_gain = 0.01;
};

struct NelderMeadResult {
  std::vector<double> x;
  double f = 0;
  std::int64_t calls = 0;
  bool converged = false;  // the last simplex's f spread fell below the tolerance
  int restarts = 0;        // simplexes rebuilt after converging
};

// Minimises f from `start` with an initial simplex of per-coordinate steps `step` (a vertex
// steps down instead when start + step would leave the cube). f may return +inf (rejected).
NelderMeadResult nelder_mead_unit_cube(const std::function<double(const std::vector<double>&)>& f,
                                       std::vector<double> start, const std::vector<double>& step,
                                       const NelderMeadSettings& settings);

}  // namespace sublens::optimize
