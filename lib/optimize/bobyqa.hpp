// Bounded derivative-free maximisation by quadratic models: Powell's BOBYQA (Powell 2009,
// "The BOBYQA algorithm for bound constrained optimization without derivatives", DAMTP
// 2009/NA06), through NLopt (LN_BOBYQA). Each trust-region step fits a quadratic to 2n + 1
// interpolation points, so on a smooth ln L it converges in O(n^2)-O(n^3) calls where
// Nelder-Mead in 21 dimensions had not converged after 5000 (full-size grid cells: polish
// gains of 10-220 nats, most unconverged). Works in the unit cube of the free parameters, as
// nelder_mead_unit_cube.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace sublens::optimize {

struct BobyqaSettings {
  std::int64_t max_calls = 2000;
  // A run stops when its trust region has shrunk below x_tolerance in every coordinate (unit
  // cube), or a step changes f by less than f_tolerance (absolute; 0: off; NLopt's test
  // fires on single poor steps, 1e-4 stopped a 21-parameter polish 4 nats short).
  double f_tolerance = 0.0;
  double x_tolerance = 1e-7;
  // A finished run is restarted from its best point with the initial steps while calls
  // remain, until a restart gains less than this (as nelder_mead_unit_cube's).
  double restart_gain = 0.01;
};

struct BobyqaResult {
  std::vector<double> x;
  double f = 0;
  std::int64_t calls = 0;
  bool converged = false;  // the last run stopped by a tolerance, not by the call budget
  int restarts = 0;
  std::string stop;        // NLopt's reason for the last run
};

// Minimises f over [0, 1]^n from `start` with initial trust-region radius from `step` (per
// coordinate; NLopt scales its radius by them). f may return +inf (a rejected point): it is
// replaced by the worst finite value seen plus a margin, which BOBYQA's model treats as a
// wall, since its interpolation cannot take infinities.
BobyqaResult bobyqa_unit_cube(const std::function<double(const std::vector<double>&)>& f,
                              std::vector<double> start, const std::vector<double>& step,
                              const BobyqaSettings& settings);

}  // namespace sublens::optimize
