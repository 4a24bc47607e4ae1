// Benchmark problems with known evidence (notes/samplers.md §1), prior boxes included:
// * correlated-gaussian: normalised N(0, C), C_ii = 1, C_ij = rho; U[-5, 5]^d.
//   Truth: -d ln 10 (the box holds all but < 1e-5 of the mass for rho <= 0.9, d <= 20).
// * shells: two Gaussian shells (Feroz, Hobson & Bridges 2009 §6.2), radius 2, width 0.1,
//   centres (+-3.5, 0, ...); L is their sum; U[-6, 6]^d. Truth: 1-D radial quadrature.
// * eggbox: ln L = (2 + cos(x/2) cos(y/2))^5 on U[0, 10 pi]^2 (d = 2 only).
//   Truth: a midpoint rule on a fine grid, summed in logs.
// * rosenbrock-pairs: d/2 independent bananas, ln L = -sum[(1-x)^2 + 100 (y - x^2)^2];
//   x in [-5, 5], y in [-5, 30]. Truth: (d/2) times a 1-D quadrature over x of the y-integral
//   (an erf difference), so the box is honoured exactly.
// * gaussian-pair: two separated isotropic Gaussians of unequal width and weight (issue 6
//   item 5), L = 0.4 N(x; -3.5 e1, 0.4^2 I) + 0.6 N(x; +3.5 e1, 0.32^2 I) on U[-6, 6]^d.
//   The narrow mode peaks (0.6/0.4) (0.4/0.32)^d times higher, the wide one holds more
//   prior volume at every lower level (at 10-D: 10% of it where the contour splits), so a
//   live set that drifts keeps the wrong share. Truth: -d ln 12 (each Gaussian > 6 sigma
//   inside the box: truncation < 1e-6); posterior weight of x_1 < 0: 0.4 (mode_weight).
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "sampler/nested.hpp"

namespace sublens::sampler {

struct TestProblem {
  std::string name;
  int dim = 0;
  std::vector<Prior> priors;
  LogLikelihood log_likelihood;
  double truth = 0.0;        // ln Z
  std::string truth_method;  // how truth was computed
  // E_posterior[ln L] where it is known (Gaussian-shaped ln L: norm - d/2), else NaN: a
  // check of the posterior's width that ln Z alone does not give.
  double posterior_mean_log_likelihood = std::numeric_limits<double>::quiet_NaN();
  // Posterior mass with x_1 < 0 where it is known (gaussian-pair), else NaN.
  double mode_weight = std::numeric_limits<double>::quiet_NaN();
};

// InputError for an unknown name or an unsupported dimension (eggbox: 2; rosenbrock: even).
// twist: the twisted Gaussian's b.
TestProblem make_test_problem(const std::string& name, int dim, double rho = 0.9, double twist = 0.5);

}  // namespace sublens::sampler
