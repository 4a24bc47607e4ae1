// Constrained-prior proposals: a new unit-cube point with ln L > threshold, from a start
// point or from the bound (notes/samplers.md §3.3).
//
// * cube: uniform in the unit cube (the phase before the first bound).
// * uniform: uniform in the union of ellipsoids (rejection; low dimension).
// * slice: random-direction slice sampling (Neal 2003 §4; PolyChord's whitened directions,
//   Handley et al. 2015), the workhorse for 10-22 parameters. Directions are the axes of the
//   ellipsoid holding the start point times a random orthonormal basis (one fresh basis per d
//   slices). The bracket on each line is the chord of that ellipsoid, stepped out by its
//   width while an end is still above the threshold, then shrunk toward the current point
//   (Neal's shrinkage). It depends on the line only, not on the position along it, so the
//   kernel is reversible; a point outside its line's bracket skips that slice. (A window of
//   the ellipsoid's width placed at random, Neal 2003 §4.1, mixed far worse on the 10-D
//   Rosenbrock bananas: +1.2 nats at K=400, -6.6 at K=100.) Points outside the cube are
//   rejected without a likelihood call. A chain that never moved is reported as such, so the
//   caller never receives an unmoved point.
// * walk: a random walk at the threshold (dynesty's "rwalk", which the paper's software used
//   with walks = 5 for 10-20 parameters; notes/pyautolens.md §7): from a live point, `walks`
//   steps x' = x + scale A b (A the axes of the ellipsoid holding x, b uniform in the unit
//   ball), each accepted when ln L(x') > threshold, continued until at least one step was
//   accepted. Far cheaper per new point than slicing (walks calls), at the price of more
//   correlated live points; the caller adapts `scale` to an acceptance fraction.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "sampler/ellipsoid.hpp"
#include "sampler/random.hpp"

namespace sublens::sampler {

// ln L at a unit-cube point; -inf outside the cube (the caller does not count those).
// Adds 1 to `calls` for every real evaluation.
using UnitLogLikelihood = std::function<double(const Vector& unit, std::int64_t& calls)>;

struct ChainResult {
  Vector unit;
  double log_likelihood = -kInfinity;
  std::int64_t calls = 0;
  bool moved = false;  // false: no acceptable point was found; the result must be dropped
  std::int64_t accepted = 0, rejected = 0;  // random-walk steps (for the scale adaptation)
};

struct WalkSettings {
  int walks = 5;            // steps per new point (at least; more until one is accepted)
  double scale = 1.0;       // step length in units of the ellipsoid's axes
  int max_steps_factor = 50;  // give up after walks * this steps without an acceptance
};

// How a slice's first bracket is made along its line through the current point x.
//  kChord: the chord of the enlarged ellipsoid, a function of the line alone (every point of
//    the line builds the same one); a point the chain took outside the ellipsoid has lines
//    that mostly miss it, and those slices leave it where it is.
//  kSteppingOut: Neal (2003) §4 (Fig. 3): an interval of the ellipsoid's diameter along the
//    direction, placed at random about x, stepped out by that width with the limit split at
//    random between the ends (reversible from any x, inside the ellipsoid or not).
enum class SliceBracket { kChord, kSteppingOut };

struct SliceSettings {
  SliceBracket bracket = SliceBracket::kChord;
  int slices = 0;                 // slice moves per new point (> 0)
  int max_step_out = 100;         // step-outs per end before giving up extending
  int max_shrink = 200;           // shrinkage draws per slice before the slice fails
  double min_relative_width = 1e-12;  // the bracket collapsed onto the start point
  int max_extra_slices_factor = 10;   // extra slices allowed when nothing moved yet
};

ChainResult propose_cube(int dim, double threshold, const UnitLogLikelihood& log_likelihood,
                         Random& random, std::int64_t max_draws);

ChainResult propose_uniform(const Bound& bound, double threshold,
                            const UnitLogLikelihood& log_likelihood, Random& random,
                            std::int64_t max_draws);

ChainResult propose_slice(const Bound& bound, const Vector& start, double start_log_likelihood,
                          double threshold, const UnitLogLikelihood& log_likelihood,
                          Random& random, const SliceSettings& settings);

ChainResult propose_walk(const Bound& bound, const Vector& start, double start_log_likelihood,
                         double threshold, const UnitLogLikelihood& log_likelihood, Random& random,
                         const WalkSettings& settings);

// The walk's new scale after a batch with `accepted` of `accepted + rejected` steps taken:
// multiplicative, toward the target acceptance fraction (dynesty's rwalk rule in spirit:
// scale *= exp((f - target) / (d max(target, 1 - target)))), capped at sqrt(d).
double adapt_walk_scale(double scale, std::int64_t accepted, std::int64_t rejected, double target,
                        int dim);

bool inside_unit_cube(const Vector& unit);

}  // namespace sublens::sampler
