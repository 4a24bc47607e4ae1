// GCC 12 with -march=native (AVX-512) reports false -W(maybe-)uninitialized inside Eigen's
// inlined decompositions (GCC bug 105593); silence only that here.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"

#include "sampler/test_problems.hpp"

#include <cmath>

#include <Eigen/Cholesky>

#include "core/error.hpp"
#include "sampler/integrator.hpp"

namespace sublens::sampler {

namespace {

// Composite Simpson rule on n (even) intervals: plenty for these smooth 1-D integrands.
template <typename F>
double simpson(F f, double a, double b, int n) {
  const double h = (b - a) / n;
  double sum = f(a) + f(b);
  for (int i = 1; i < n; ++i) sum += f(a + i * h) * (i % 2 ? 4.0 : 2.0);
  return sum * h / 3.0;
}

TestProblem correlated_gaussian(int dim, double rho) {
  if (!(rho > -1.0 / (dim - 1 > 0 ? dim - 1 : 1) && rho < 1.0)) {
    throw core::InputError(core::Location{"", "--rho"}, "correlation makes C singular",
                           core::to_string_exact(rho), "-1/(d-1) < rho < 1");
  }
  Matrix covariance = Matrix::Constant(dim, dim, rho);
  covariance.diagonal().setOnes();
  const Eigen::LLT<Matrix> cholesky(covariance);
  const Matrix factor = cholesky.matrixL();
  double log_det = 0.0;
  for (int i = 0; i < dim; ++i) log_det += 2.0 * std::log(factor(i, i));
  const double norm = -0.5 * dim * std::log(2.0 * M_PI) - 0.5 * log_det;
  TestProblem p;
  p.name = "correlated-gaussian";
  p.dim = dim;
  p.priors.assign(static_cast<std::size_t>(dim), Prior::uniform(-5.0, 5.0));
  p.log_likelihood = [factor, norm, dim](const std::vector<double>& theta) {
    Vector x = Eigen::Map<const Vector>(theta.data(), dim);
    const Vector z = factor.triangularView<Eigen::Lower>().solve(x);
    return norm - 0.5 * z.squaredNorm();
  };
  p.truth = -dim * std::log(10.0);
  p.truth_method = "analytic (-d ln 10; box truncation < 1e-5)";
  p.posterior_mean_log_likelihood = norm - 0.5 * dim;
  return p;
}

TestProblem shells(int dim) {
  const double radius = 2.0, width = 0.1, offset = 3.5;
  TestProblem p;
  p.name = "shells";
  p.dim = dim;
  p.priors.assign(static_cast<std::size_t>(dim), Prior::uniform(-6.0, 6.0));
  const double log_norm = -0.5 * std::log(2.0 * M_PI * width * width);
  p.log_likelihood = [=](const std::vector<double>& theta) {
    double r1 = 0.0, r2 = 0.0;
    for (int i = 0; i < dim; ++i) {
      const double c = i == 0 ? offset : 0.0;
      r1 += (theta[static_cast<std::size_t>(i)] - c) * (theta[static_cast<std::size_t>(i)] - c);
      r2 += (theta[static_cast<std::size_t>(i)] + c) * (theta[static_cast<std::size_t>(i)] + c);
    }
    const double a = -0.5 * std::pow((std::sqrt(r1) - radius) / width, 2);
    const double b = -0.5 * std::pow((std::sqrt(r2) - radius) / width, 2);
    const double larger = std::max(a, b);
    return log_norm + larger + std::log(std::exp(a - larger) + std::exp(b - larger));
  };
  // One shell over R^d: S_{d-1} int rho^{d-1} N(rho; r, w) d rho, S_{d-1} = 2 pi^{d/2}/Gamma(d/2).
  // Integrated in logs around the peak (rho^{d-1} is huge at d = 30); the box [-6, 6] holds
  // the shells: their outer edge 5.5 is 5 widths inside 6, so the cut-off mass is < 1e-6.
  const double log_surface = std::log(2.0) + 0.5 * dim * std::log(M_PI) - std::lgamma(0.5 * dim);
  const double log_peak = (dim - 1) * std::log(radius);
  const double radial = simpson(
      [&](double rho) {
        return std::exp((dim - 1) * std::log(rho) - log_peak + log_norm -
                        0.5 * std::pow((rho - radius) / width, 2));
      },
      radius - 20 * width, radius + 20 * width, 20000);
  p.truth = std::log(2.0) + log_surface + log_peak + std::log(radial) - dim * std::log(12.0);
  p.truth_method = "1-D radial quadrature (Simpson, 20000 intervals over r +- 20 w)";
  return p;
}

TestProblem eggbox() {
  TestProblem p;
  p.name = "eggbox";
  p.dim = 2;
  p.priors.assign(2, Prior::uniform(0.0, 10.0 * M_PI));
  p.log_likelihood = [](const std::vector<double>& theta) {
    return std::pow(2.0 + std::cos(0.5 * theta[0]) * std::cos(0.5 * theta[1]), 5.0);
  };
  // Midpoint rule, summed relative to the maximum 3^5 = 243; the peaks have sigma ~ 0.1, so
  // 4000 cells per side (h = 0.008) converge to far better than 1e-3.
  const int n = 4000;
  const double h = 10.0 * M_PI / n;
  std::vector<double> cos_half(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) cos_half[static_cast<std::size_t>(i)] = std::cos(0.5 * (i + 0.5) * h);
  double sum = 0.0;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const double v = 2.0 + cos_half[static_cast<std::size_t>(i)] * cos_half[static_cast<std::size_t>(j)];
      const double v2 = v * v;
      sum += std::exp(v2 * v2 * v - 243.0);
    }
  }
  p.truth = 243.0 + std::log(sum * h * h) - 2.0 * std::log(10.0 * M_PI);
  p.truth_method = "midpoint rule, 4000^2 cells";
  return p;
}

TestProblem rosenbrock_pairs(int dim) {
  if (dim % 2 != 0) {
    throw core::InputError(core::Location{"", "--dim"}, "rosenbrock-pairs needs an even dimension",
                           std::to_string(dim), "2, 4, 6, ...");
  }
  TestProblem p;
  p.name = "rosenbrock-pairs";
  p.dim = dim;
  for (int i = 0; i < dim / 2; ++i) {
    p.priors.push_back(Prior::uniform(-5.0, 5.0));
    p.priors.push_back(Prior::uniform(-5.0, 30.0));
  }
  p.log_likelihood = [dim](const std::vector<double>& theta) {
    double sum = 0.0;
    for (int i = 0; i < dim; i += 2) {
      const double x = theta[static_cast<std::size_t>(i)], y = theta[static_cast<std::size_t>(i) + 1];
      sum += (1.0 - x) * (1.0 - x) + 100.0 * (y - x * x) * (y - x * x);
    }
    return -sum;
  };
  // int_{-5}^{30} exp(-100 (y - x^2)^2) dy = sqrt(pi)/20 [erf(10 (30 - x^2)) - erf(10 (-5 - x^2))]
  const double pair = simpson(
      [](double x) {
        return std::exp(-(1.0 - x) * (1.0 - x)) * std::sqrt(M_PI) / 20.0 *
               (std::erf(10.0 * (30.0 - x * x)) - std::erf(10.0 * (-5.0 - x * x)));
      },
      -5.0, 5.0, 20000);
  p.truth = 0.5 * dim * (std::log(pair) - std::log(10.0 * 35.0));
  p.truth_method = "1-D quadrature over x of the exact y-integral (Simpson, 20000 intervals)";
  return p;
}


// Haario, Saksman & Tamminen (1999)'s twisted ("banana") Gaussian: x1 = s z1,
// x2 = z2 - b (x1^2 - s^2), x_i = z_i (i >= 3) for z ~ N(0, I_d). The map has Jacobian
// 1/s, so L = N(z; 0, I) / s is normalised over R^d and ln L = norm - |z|^2 / 2 exactly;
// hence E_post[ln L] = norm - d/2, var(x1) = s^2, E[x2] = 0 and var(x2) = 1 + 2 b^2 s^4.
// s = 3 and the default b = 0.5: x2 runs from +4.5 down to -36 at x1 = +-3 s, a long thin curved ridge
// (the kind the NFW kappa_s - r_s - Psi degeneracy makes). Box: x1 in [-15, 15] (5 s),
// x2 in [-0.5 (225 - 9) - 5, 4.5 + 5], the others [-5, 5]: each cuts < 1e-6 of the mass.
TestProblem twisted_gaussian(int dim, double b) {
  if (dim < 2) {
    throw core::InputError(core::Location{"", "--dim"}, "twisted-gaussian needs two dimensions",
                           std::to_string(dim), ">= 2");
  }
  const double s = 3.0;
  const double x1_max = 5.0 * s, x2_low = -b * (x1_max * x1_max - s * s) - 5.0,
               x2_high = b * s * s + 5.0;
  TestProblem p;
  p.name = "twisted-gaussian";
  p.dim = dim;
  p.priors.push_back(Prior::uniform(-x1_max, x1_max));
  p.priors.push_back(Prior::uniform(x2_low, x2_high));
  for (int i = 2; i < dim; ++i) p.priors.push_back(Prior::uniform(-5.0, 5.0));
  const double norm = -0.5 * dim * std::log(2.0 * M_PI) - std::log(s);
  p.log_likelihood = [=](const std::vector<double>& theta) {
    const double z1 = theta[0] / s;
    const double z2 = theta[1] + b * (theta[0] * theta[0] - s * s);
    double sum = z1 * z1 + z2 * z2;
    for (int i = 2; i < dim; ++i) sum += theta[static_cast<std::size_t>(i)] * theta[static_cast<std::size_t>(i)];
    return norm - 0.5 * sum;
  };
  p.truth = -std::log(2.0 * x1_max) - std::log(x2_high - x2_low) - (dim - 2) * std::log(10.0);
  p.truth_method = "analytic (normalised density over the box; truncation < 1e-5)";
  p.posterior_mean_log_likelihood = norm - 0.5 * dim;
  return p;
}

TestProblem gaussian_pair(int dim) {
  const double offset = 3.5, weight_wide = 0.4, sigma_wide = 0.4, sigma_narrow = 0.32, half = 6.0;
  TestProblem p;
  p.name = "gaussian-pair";
  p.dim = dim;
  p.priors.assign(static_cast<std::size_t>(dim), Prior::uniform(-half, half));
  const double log_wide = std::log(weight_wide) - dim * std::log(sigma_wide * std::sqrt(2.0 * M_PI));
  const double log_narrow = std::log(1.0 - weight_wide) - dim * std::log(sigma_narrow * std::sqrt(2.0 * M_PI));
  p.log_likelihood = [=](const std::vector<double>& theta) {
    double r_wide = 0.0, r_narrow = 0.0;
    for (int i = 0; i < dim; ++i) {
      const double x = theta[static_cast<std::size_t>(i)];
      const double c = i == 0 ? offset : 0.0;
      r_wide += (x + c) * (x + c);
      r_narrow += (x - c) * (x - c);
    }
    const double a = log_wide - 0.5 * r_wide / (sigma_wide * sigma_wide);
    const double b = log_narrow - 0.5 * r_narrow / (sigma_narrow * sigma_narrow);
    return log_add_exp(a, b);
  };
  p.truth = -dim * std::log(2.0 * half);
  p.truth_method = "analytic (-d ln 12; box truncation < 1e-6)";
  p.mode_weight = weight_wide;
  return p;
}

}  // namespace

TestProblem make_test_problem(const std::string& name, int dim, double rho, double twist) {
  if (dim < 1 || dim > 100) {
    throw core::InputError(core::Location{"", "--dim"}, "dimension out of range",
                           std::to_string(dim), "1 to 100");
  }
  if (name == "correlated-gaussian") return correlated_gaussian(dim, rho);
  if (name == "shells") return shells(dim);
  if (name == "eggbox") {
    if (dim != 2) {
      throw core::InputError(core::Location{"", "--dim"}, "eggbox is two-dimensional",
                             std::to_string(dim), "2");
    }
    return eggbox();
  }
  if (name == "rosenbrock-pairs") return rosenbrock_pairs(dim);
  if (name == "twisted-gaussian") return twisted_gaussian(dim, twist);
  if (name == "gaussian-pair") return gaussian_pair(dim);
  throw core::InputError(core::Location{"", "--problem"}, "unknown problem", "\"" + name + "\"",
                         "correlated-gaussian, shells, eggbox, rosenbrock-pairs, twisted-gaussian or gaussian-pair");
}

}  // namespace sublens::sampler
