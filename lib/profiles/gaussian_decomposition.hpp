// Gaussian decomposition of a radial profile (Shajib 2019, MNRAS 488, 1387, §2.2 eq. 9-11;
// notes/lensing-formulas.md §2): any elliptical profile whose convergence is kappa(R) on
// similar ellipses gets its deflection as a sum of elliptical Gaussians (profiles/gaussian.hpp)
// sharing its centre, axis ratio and position angle.
//
//   kappa(R) = (1/sqrt(2 pi)) int f(sigma) exp(-R^2 / (2 sigma^2)) d ln sigma,
//   f(sigma) ~= sum_{n=0}^{2P} eta_n Re kappa(sigma chi_n)          (Euler algorithm,
//                                                                     Abate & Whitt 2006)
//   chi_n = sqrt(2 P ln10 / 3 + 2 pi i n),  eta_n = (-1)^n 2 sqrt(2 pi) 10^(P/3) xi_n,
//   xi_0 = 1/2, xi_n = 1 (1 <= n <= P), xi_2P = 2^-P,
//   xi_{2P-k} = xi_{2P-k+1} + 2^-P binom(P, k) (1 <= k < P);
// then the trapezoid rule on N log-spaced sigma_j in [sigma_min, sigma_max]:
//   A_j = w_j f(sigma_j) dln(sigma) / sqrt(2 pi), w = 1/2 at both ends, 1 inside,
//   kappa(R) ~= sum_j A_j exp(-R^2 / (2 sigma_j^2)).
// kappa must be evaluated at complex radii (RadialProfile::value(complex)): the analytic
// continuation from the positive real axis into the sector 0 <= arg R < pi/4.
//
// Where it fails: when kappa is (nearly) a single Gaussian, f(sigma) is (nearly) a delta
// function the inversion cannot represent (a cored Sersic with n ~ 0.5, alpha = 2), and when the
// continuation has a singularity inside the sector (a cored Sersic with alpha > 4 has branch
// points at R = r_b e^(i pi/alpha)). `decompose` detects this by comparing the 1-D sum with the
// profile on a log grid of check radii, and then tries a direct least-squares fit of the
// amplitudes on the same sigma grid (a linear problem, relative residuals, as Cappellari 2002's
// MGE fits), keeping whichever is more accurate.
//
// Units: radii and sigmas in the profile's own radius convention [arcsec]; amplitudes in the
// profile's units (peak value of each Gaussian).
#pragma once

#include <complex>
#include <string>
#include <vector>

#include "core/numerics.hpp"

namespace sublens::profiles {

// A 1-D profile with its analytic continuation.
class RadialProfile {
 public:
  virtual ~RadialProfile() = default;
  virtual double value(double radius) const = 0;
  virtual std::complex<double> value(std::complex<double> radius) const = 0;
};

struct DecompositionSettings {
  int gaussians = 30;       // N; paper: 30
  double sigma_min = 0.01;  // [arcsec]; the factories set these from core::Numerics
  double sigma_max = 50.0;
  int euler_terms = 20;     // P (2P + 1 profile evaluations per Gaussian); error floor ~10^(-P/3)
  // Failure detection: the relative error of the enclosed mass m(R) = int_0^R kappa(t) t dt of
  // the 1-D sum (equivalently of the circularised deflection 2 m(R)/R, what lensing feels) at
  // radii in [check_inner * sigma_min, check_outer * sigma_max]. The true m(R) comes from
  // Simpson's rule in ln R with table_points_per_efold points per e-fold from
  // 1e-3 * sigma_min (relative accuracy ~1e-9 at 32).
  double check_inner = 2.0;
  double check_outer = 0.5;
  int table_points_per_efold = 32;
  // Above this check error the least-squares decomposition is tried (and kept if better).
  double fallback_tolerance = 1e-4;
  // Least squares: relative residuals of kappa (where kappa > kappa_floor * max kappa) and of
  // m(R) on the table radii in [sigma_min, sigma_max], thinned to this many rows per Gaussian.
  int least_squares_rows_per_gaussian = 4;
  double kappa_floor = 1e-10;

  // The paper's settings for Sersic-family profiles (Table 3: 30 Gaussians, sigma in
  // [0.01, 50] r_e): N, P and sigma in [decomposition_sigma_min_re, decomposition_sigma_max_re]
  // * max(effective_radius, radius_break). The paper scales by r_e alone, which assumes r_e is
  // the profile's size; a cored Sersic with r_b > r_e (light fits do this: the paper's own
  // projection-1 component r_e 0.02", r_c 0.27") is flat inside r_b and extends over a few r_b,
  // so the r_e rule drops the mass beyond ~0.3 sigma_max. Measured on our p1 light fit's
  // components (r_e 0.005", r_b 0.29" and 0.96"): deflections 14% and 39% short at 1".
  static DecompositionSettings sersic_family(const core::Numerics& numerics,
                                             double effective_radius, double radius_break = 0.0);
  // The paper's settings for the NFW: sigma in [decomposition_sigma_min_rs,
  // decomposition_sigma_max_rs] * scale_radius.
  static DecompositionSettings nfw(const core::Numerics& numerics, double scale_radius);
  // The NFW needed only inside `window` arcsec of its centre (ProfileContext::deflection_window):
  // sigma in [sigma_min, min(paper's sigma_max, window_sigma_factor * window)], 4 Gaussians per
  // decade (at least minimum_window_gaussians; the paper's are 6.2), least squares on those radii
  // (the Euler sum needs the whole sigma range). A 4" window keeps 12-15 of the 30 Gaussians
  // for Table 2's r_s of 10-50", with deflection errors inside it of 5e-4 to 3e-3 (the paper's
  // 30: 3e-4 to 2e-3; tests/unit/profiles/nfw_test.cpp).
  static DecompositionSettings nfw_window(const core::Numerics& numerics, double scale_radius, double window);
  static constexpr double window_sigma_factor = 4.0;
  static constexpr int minimum_window_gaussians = 10;
  static constexpr double window_gaussians_per_decade = 4.0;
  bool least_squares_only = false;
};

enum class DecompositionMethod { kEuler, kLeastSquares };
std::string to_string(DecompositionMethod method);

struct GaussianDecomposition {
  std::vector<double> amplitudes;  // peak value of each Gaussian
  std::vector<double> sigmas;      // [arcsec], increasing
  DecompositionMethod method = DecompositionMethod::kEuler;
  double check_error = 0;        // max relative error of the enclosed mass at the check radii
  double euler_check_error = 0;  // the Euler decomposition's, even when it was replaced
};

// The sum of the Gaussians at radius R.
double evaluate(const GaussianDecomposition& decomposition, double radius);

// Shajib's Euler-algorithm decomposition (no fallback).
GaussianDecomposition decompose_euler(const RadialProfile& profile,
                                      const DecompositionSettings& settings);
// Linear least squares for the amplitudes on the same sigma grid (relative residuals).
GaussianDecomposition decompose_least_squares(const RadialProfile& profile,
                                              const DecompositionSettings& settings);
// Euler, with the least-squares fallback when its check error exceeds fallback_tolerance.
GaussianDecomposition decompose(const RadialProfile& profile,
                                const DecompositionSettings& settings);

}  // namespace sublens::profiles
