// Posterior refinement by an affine-invariant ensemble (Goodman & Weare 2010, the "stretch
// move"; Foreman-Mackey et al. 2013 §3 for the two-half parallel update), run on the unit cube
// after a nested run and started from its equal-weight posterior samples.
//
// Why: at the few live points of the paper's searches (50 in 10-18 parameters) the nested
// run's posterior is too narrow. Over truths drawn from the priors of the injection fits
// (scripts/injection-coverage.sh, results/bench/injection-coverage.md) 51% (eBPL) and 43%
// (decomposed) of the truths fell inside their 68% intervals, and on the 17-D twisted Gaussian
// E_post[ln L] is 1.8-2.3 nats too high (results/bench/sampler-curved.md): short slice chains
// leave the live set correlated. A Markov chain whose target is the posterior itself (on the
// cube the prior is uniform, so the target is L(theta(u)) on [0, 1]^d) relaxes those samples
// towards the posterior at a fraction of the cost of more live points.
//
// The move: for walker k of one half, a partner j from the other half and z ~ g(z) proportional
// to 1/sqrt(z) on [1/a, a]; y = x_j + z (x_k - x_j), accepted with probability
// min(1, z^(d-1) L(y) / L(x_k)); points outside the cube are rejected without a call. Each
// half is updated from the other's current positions, so its walkers are independent and run
// in parallel; every draw comes from a stream of (seed, step, walker), so the result does not
// depend on the thread count.
#pragma once

#include <cstdint>
#include <vector>

#include "sampler/ellipsoid.hpp"
#include "sampler/proposal.hpp"

namespace sublens::sampler {

struct EnsembleSettings {
  int steps = 0;                  // updates of every walker; 0 = no refinement
  int walkers_per_dimension = 2;  // walkers = max(4, this x free parameters), rounded up to even
  double stretch = 2.0;           // a: the scale of the stretch (Goodman & Weare's default)
  double burn_in_fraction = 0.5;  // the first steps dropped from the returned positions
};

struct EnsembleRun {
  std::vector<Vector> unit;            // kept positions, step-major (steps after burn-in x walkers)
  std::vector<double> log_likelihood;  // at those positions
  std::int64_t calls = 0;              // likelihood evaluations (outside-cube draws not counted)
  double acceptance = 0.0;             // accepted / proposed moves
  int walkers = 0;
};

int ensemble_walkers(int free_dim, const EnsembleSettings& settings);

// starts: walker starting points (unit cube, finite ln L); their count must equal
// ensemble_walkers(dim, settings). threads > 1 evaluates a half's walkers in parallel.
EnsembleRun run_stretch_ensemble(const UnitLogLikelihood& log_likelihood,
                                 const std::vector<Vector>& starts,
                                 const std::vector<double>& start_log_likelihood,
                                 const EnsembleSettings& settings, std::uint64_t seed, int threads);

}  // namespace sublens::sampler
