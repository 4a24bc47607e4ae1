#include "profiles/gaussian_decomposition.hpp"

#include <algorithm>
#include <cmath>

// GCC 12 reports false -Wmaybe-uninitialized inside Eigen's AVX-512 reductions (-march=native).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <Eigen/Dense>

#include "core/error.hpp"

namespace sublens::profiles {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kLn10 = 2.30258509299404568402;

void check_settings(const DecompositionSettings& s) {
  if (s.gaussians < 2 || !(s.sigma_min > 0.0) || !(s.sigma_max > s.sigma_min) ||
      s.euler_terms < 1 || s.table_points_per_efold < 2 || s.least_squares_rows_per_gaussian < 1 ||
      !(s.check_outer * s.sigma_max > s.check_inner * s.sigma_min)) {
    throw core::InternalError("Gaussian decomposition: invalid settings (N " +
                              std::to_string(s.gaussians) + ", sigma [" +
                              core::to_string_exact(s.sigma_min) + ", " +
                              core::to_string_exact(s.sigma_max) + "], P " +
                              std::to_string(s.euler_terms) + ")");
  }
}

// N values log-spaced in [lo, hi].
std::vector<double> log_grid(double lo, double hi, int n) {
  std::vector<double> grid(n);
  const double step = std::log(hi / lo) / (n - 1);
  for (int i = 0; i < n; ++i) grid[i] = lo * std::exp(step * i);
  grid.back() = hi;
  return grid;
}

// The profile tabulated on a log grid with its enclosed mass m(R) = int_0^R kappa t dt
// (Simpson's rule in ln R; kappa taken constant below the first radius).
struct ProfileTable {
  std::vector<double> radius, kappa, mass;
};

ProfileTable tabulate(const RadialProfile& profile, const DecompositionSettings& s) {
  const double lo = 1e-3 * s.sigma_min, hi = 3.0 * s.sigma_max;
  const int halves = std::max(
      2, static_cast<int>(std::ceil(0.5 * std::log(hi / lo) * s.table_points_per_efold)));
  const int fine = 2 * halves + 1;
  const double h = std::log(hi / lo) / (fine - 1);
  std::vector<double> r(fine), k(fine), f(fine);
  for (int i = 0; i < fine; ++i) {
    r[i] = lo * std::exp(h * i);
    k[i] = profile.value(r[i]);
    f[i] = k[i] * r[i] * r[i];  // dm/dln R
  }
  ProfileTable table;
  double mass = 0.5 * f[0];
  table.radius.push_back(r[0]);
  table.kappa.push_back(k[0]);
  table.mass.push_back(mass);
  for (int i = 1; i <= halves; ++i) {
    mass += h / 3.0 * (f[2 * i - 2] + 4.0 * f[2 * i - 1] + f[2 * i]);
    table.radius.push_back(r[2 * i]);
    table.kappa.push_back(k[2 * i]);
    table.mass.push_back(mass);
  }
  return table;
}

// m(R) of the Gaussian sum: sum_j A_j sigma_j^2 (1 - exp(-R^2 / (2 sigma_j^2))).
double enclosed(const GaussianDecomposition& d, double radius) {
  double sum = 0.0;
  for (std::size_t j = 0; j < d.sigmas.size(); ++j) {
    const double s2 = d.sigmas[j] * d.sigmas[j];
    sum += d.amplitudes[j] * s2 * -std::expm1(-radius * radius / (2.0 * s2));
  }
  return sum;
}

double check_error(const ProfileTable& table, const GaussianDecomposition& d,
                   const DecompositionSettings& s) {
  const double lo = s.check_inner * s.sigma_min, hi = s.check_outer * s.sigma_max;
  double worst = 0.0;
  for (std::size_t i = 0; i < table.radius.size(); ++i) {
    if (table.radius[i] < lo || table.radius[i] > hi) continue;
    const double error =
        std::abs(enclosed(d, table.radius[i]) - table.mass[i]) / std::abs(table.mass[i]);
    worst = std::max(worst, std::isfinite(error) ? error : HUGE_VAL);
  }
  return worst;
}

GaussianDecomposition euler_amplitudes(const RadialProfile& profile,
                                       const DecompositionSettings& s);
GaussianDecomposition least_squares_amplitudes(const ProfileTable& table,
                                               const DecompositionSettings& s);

}  // namespace

DecompositionSettings DecompositionSettings::sersic_family(const core::Numerics& numerics,
                                                           double effective_radius,
                                                           double radius_break) {
  DecompositionSettings s;
  s.gaussians = numerics.decomposition_gaussians;
  s.euler_terms = numerics.decomposition_euler_terms;
  const double scale = std::max(effective_radius, radius_break);
  s.sigma_min = numerics.decomposition_sigma_min_re * scale;
  s.sigma_max = numerics.decomposition_sigma_max_re * scale;
  return s;
}

DecompositionSettings DecompositionSettings::nfw(const core::Numerics& numerics,
                                                 double scale_radius) {
  DecompositionSettings s;
  s.gaussians = numerics.decomposition_gaussians;
  s.euler_terms = numerics.decomposition_euler_terms;
  s.sigma_min = numerics.decomposition_sigma_min_rs * scale_radius;
  s.sigma_max = numerics.decomposition_sigma_max_rs * scale_radius;
  return s;
}

DecompositionSettings DecompositionSettings::nfw_window(const core::Numerics& numerics, double scale_radius,
                                                        double window) {
  DecompositionSettings s = nfw(numerics, scale_radius);
  const double sigma_max = std::min(s.sigma_max, window_sigma_factor * window);
  if (!(window > 0.0) || sigma_max <= s.sigma_min || sigma_max >= s.sigma_max) return s;
  s.gaussians = std::max(minimum_window_gaussians,
                         static_cast<int>(std::ceil(window_gaussians_per_decade * std::log10(sigma_max / s.sigma_min))));
  s.sigma_max = sigma_max;
  s.least_squares_only = true;
  return s;
}

std::string to_string(DecompositionMethod method) {
  return method == DecompositionMethod::kEuler ? "euler" : "least_squares";
}

double evaluate(const GaussianDecomposition& d, double radius) {
  double sum = 0.0;
  const double r2 = radius * radius;
  for (std::size_t j = 0; j < d.sigmas.size(); ++j) {
    sum += d.amplitudes[j] * std::exp(-r2 / (2.0 * d.sigmas[j] * d.sigmas[j]));
  }
  return sum;
}

GaussianDecomposition decompose_euler(const RadialProfile& profile,
                                      const DecompositionSettings& s) {
  check_settings(s);
  GaussianDecomposition d = euler_amplitudes(profile, s);
  d.check_error = check_error(tabulate(profile, s), d, s);
  d.euler_check_error = d.check_error;
  return d;
}

namespace {

GaussianDecomposition euler_amplitudes(const RadialProfile& profile,
                                       const DecompositionSettings& s) {
  const int P = s.euler_terms;
  // Euler weights eta_n and nodes chi_n (Shajib 2019 eq. 11; Abate & Whitt 2006).
  std::vector<double> xi(2 * P + 1, 1.0);
  xi[0] = 0.5;
  const double two_minus_p = std::pow(2.0, -P);
  xi[2 * P] = two_minus_p;
  double binomial = 1.0;  // binom(P, k), built up with k
  for (int k = 1; k < P; ++k) {
    binomial = binomial * (P - k + 1) / k;
    xi[2 * P - k] = xi[2 * P - k + 1] + two_minus_p * binomial;
  }
  std::vector<double> eta(2 * P + 1);
  std::vector<std::complex<double>> chi(2 * P + 1);
  const double scale = 2.0 * std::sqrt(2.0 * kPi) * std::pow(10.0, P / 3.0);
  for (int n = 0; n <= 2 * P; ++n) {
    eta[n] = (n % 2 == 0 ? 1.0 : -1.0) * scale * xi[n];
    chi[n] = std::sqrt(std::complex<double>(2.0 * P * kLn10 / 3.0, 2.0 * kPi * n));
  }

  GaussianDecomposition d;
  d.method = DecompositionMethod::kEuler;
  d.sigmas = log_grid(s.sigma_min, s.sigma_max, s.gaussians);
  d.amplitudes.resize(s.gaussians);
  const double dln = std::log(s.sigma_max / s.sigma_min) / (s.gaussians - 1);
  for (int j = 0; j < s.gaussians; ++j) {
    const double sigma = d.sigmas[j];
    double f = eta[0] * profile.value(sigma * chi[0].real());  // chi_0 is real
    for (int n = 1; n <= 2 * P; ++n) f += eta[n] * profile.value(sigma * chi[n]).real();
    const double weight = (j == 0 || j == s.gaussians - 1) ? 0.5 : 1.0;
    d.amplitudes[j] = weight * f * dln / std::sqrt(2.0 * kPi);
  }
  return d;
}

GaussianDecomposition least_squares_amplitudes(const ProfileTable& table,
                                               const DecompositionSettings& s) {
  GaussianDecomposition d;
  d.method = DecompositionMethod::kLeastSquares;
  d.sigmas = log_grid(s.sigma_min, s.sigma_max, s.gaussians);
  double largest = 0.0;
  std::vector<std::size_t> inside;
  for (std::size_t i = 0; i < table.radius.size(); ++i) {
    if (table.radius[i] < s.sigma_min || table.radius[i] > s.sigma_max) continue;
    inside.push_back(i);
    largest = std::max(largest, std::abs(table.kappa[i]));
  }
  const std::size_t wanted = static_cast<std::size_t>(s.gaussians) * s.least_squares_rows_per_gaussian;
  const std::size_t stride = std::max<std::size_t>(1, inside.size() / std::max<std::size_t>(1, wanted));
  std::vector<std::size_t> kappa_rows, mass_rows;
  for (std::size_t k = 0; k < inside.size(); k += stride) {
    const std::size_t i = inside[k];
    if (std::abs(table.kappa[i]) > s.kappa_floor * largest) kappa_rows.push_back(i);
    if (std::abs(table.mass[i]) > 0.0) mass_rows.push_back(i);
  }
  const std::size_t rows = kappa_rows.size() + mass_rows.size();
  if (rows < static_cast<std::size_t>(s.gaussians)) {
    throw core::NumericalError("Gaussian decomposition: the profile is negligible over the sigma "
                               "range; got " + std::to_string(rows) +
                               " usable rows; expected at least " + std::to_string(s.gaussians));
  }
  // Relative residuals of kappa (Cappellari 2002 fits MGEs so) and of the enclosed mass (which
  // pins down the tail mass that kappa rows alone leave free).
  Eigen::MatrixXd a(rows, s.gaussians);
  Eigen::VectorXd b = Eigen::VectorXd::Ones(rows);
  std::size_t row = 0;
  for (const std::size_t i : kappa_rows) {
    const double radius = table.radius[i], inv = 1.0 / table.kappa[i];
    for (int j = 0; j < s.gaussians; ++j) {
      a(row, j) = inv * std::exp(-radius * radius / (2.0 * d.sigmas[j] * d.sigmas[j]));
    }
    ++row;
  }
  for (const std::size_t i : mass_rows) {
    const double radius = table.radius[i], inv = 1.0 / table.mass[i];
    for (int j = 0; j < s.gaussians; ++j) {
      const double s2 = d.sigmas[j] * d.sigmas[j];
      a(row, j) = inv * s2 * -std::expm1(-radius * radius / (2.0 * s2));
    }
    ++row;
  }
  // Complete orthogonal decomposition: a minimum-norm solution when the Gaussian basis is
  // numerically rank-deficient (it is, for closely spaced sigmas), so amplitudes stay tame.
  Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> solver(a);
  const Eigen::VectorXd x = solver.solve(b);
  d.amplitudes.assign(x.data(), x.data() + x.size());
  return d;
}

}  // namespace

GaussianDecomposition decompose_least_squares(const RadialProfile& profile,
                                              const DecompositionSettings& s) {
  check_settings(s);
  const ProfileTable table = tabulate(profile, s);
  GaussianDecomposition d = least_squares_amplitudes(table, s);
  d.check_error = check_error(table, d, s);
  d.euler_check_error = HUGE_VAL;
  return d;
}

GaussianDecomposition decompose(const RadialProfile& profile, const DecompositionSettings& s) {
  check_settings(s);
  const ProfileTable table = tabulate(profile, s);
  if (s.least_squares_only) {
    GaussianDecomposition fitted = least_squares_amplitudes(table, s);
    fitted.check_error = check_error(table, fitted, s);
    return fitted;
  }
  GaussianDecomposition euler = euler_amplitudes(profile, s);
  euler.check_error = check_error(table, euler, s);
  euler.euler_check_error = euler.check_error;
  if (euler.check_error <= s.fallback_tolerance) return euler;
  GaussianDecomposition fitted = least_squares_amplitudes(table, s);
  fitted.check_error = check_error(table, fitted, s);
  fitted.euler_check_error = euler.check_error;
  return fitted.check_error < euler.check_error ? fitted : euler;
}

}  // namespace sublens::profiles

#pragma GCC diagnostic pop
