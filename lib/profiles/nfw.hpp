// Navarro-Frenk-White lens (Bartelmann 1996; Wright & Brainerd 2000; notes/lensing-formulas.md
// §5, notes/pyautolens.md §3.3), untruncated.
//
//   kappa = 2 kappa_s F(X),  X = R / r_s,  R = sqrt(x'^2 + y'^2/q^2) (major-axis radius, as
//   PyAutoLens's NFW), kappa_s = rho_s r_s / Sigma_cr, r_s in arcsec.
//   F(X) = (1 - G(X)) / (X^2 - 1),  G(X) = arccosh(1/X)/sqrt(1 - X^2) (X < 1),
//          arccos(1/X)/sqrt(X^2 - 1) (X > 1),  G(1) = 1, F(1) = 1/3.
// Spherical (q = 1), analytic:
//   alpha = 4 kappa_s r_s g(X)/X along (x, y)/R,  g(X) = ln(X/2) + G(X);
//   psi = 2 kappa_s r_s^2 [ln^2(X/2) - arccosh^2(1/X)] (X < 1), [ln^2(X/2) + arccos^2(1/X)] (X >= 1).
// Near X = 1 both branches cancel (0/0); |X - 1| < kNfwTaylorWindow uses Taylor series of G and
// F about X = 1 (13 terms, coefficients computed with mpmath at 40 digits), exact to 1e-16.
// Elliptical (q < 1): Gaussian decomposition of 2 kappa_s F(R/r_s) in R (paper: 30 Gaussians,
// sigma in [0.0005, 30] r_s), each Gaussian given the circularised sigma_c = sqrt(q) sigma.
// With a deflection window (the rays' farthest distance from the centre) that keeps
// X = R/r_s below ~0.8, the exact series of profiles/nfw_series.hpp replaces the Gaussians
// (relative error ~1e-13 instead of ~1e-3, and ~10x faster); rays outside the window, and
// windows the series cannot serve, fall back to the Gaussians.
//
// Singular points: kappa diverges logarithmically and alpha -> 0 at the centre; R is clipped
// below at kNfwRadialMinimum (PyAutoLens's radial_minimum for NFW-type profiles), so the
// centre gives finite kappa and alpha = 0.
#pragma once

#include <complex>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "profiles/gaussian.hpp"
#include "profiles/gaussian_decomposition.hpp"
#include "profiles/nfw_series.hpp"
#include "profiles/profile.hpp"

namespace sublens::profiles {

constexpr double kNfwRadialMinimum = 1e-6;  // arcsec
constexpr double kNfwTaylorWindow = 0.05;

// The dimensionless functions above (X > 0).
double nfw_G(double x);
double nfw_F(double x);        // kappa = 2 kappa_s F
double nfw_g(double x);        // |alpha| = 4 kappa_s r_s g / X
double nfw_h(double x);        // psi = 2 kappa_s r_s^2 h
// The spherical deflection's kernel g(X)/X^2 as a function of t = X^2 (alpha = 4 kappa_s
// (g/X^2) (x, y)): `direct` from the closed forms, the other from a table of cubic Hermite
// cells (2^-44 <= t < 2^44, closed forms outside; 512 cells per binade of t, indexed by t's
// exponent and mantissa bits, so no logarithm per ray; 1.4 MB), relative error below 1e-12
// and ~20x cheaper than the closed forms (2.5 against 50-60 ns a ray): the subhalo's
// deflections had cost a grid-search call more than the whole eBPL macro model.
double nfw_deflection_kernel_direct(double t);
double nfw_deflection_kernel(double t);
std::complex<double> nfw_F(std::complex<double> x);  // analytic continuation, for decomposition

// kappa(R) = 2 kappa_s F(R / r_s) as a RadialProfile.
class NfwRadial final : public RadialProfile {
 public:
  NfwRadial(double kappa_s, double scale_radius) : kappa_s_(kappa_s), rs_(scale_radius) {}
  double value(double radius) const override;
  std::complex<double> value(std::complex<double> radius) const override;

 private:
  double kappa_s_, rs_;
};

class NfwSpherical final : public MassProfile {
 public:
  NfwSpherical(double centre_x, double centre_y, double kappa_s, double scale_radius);
  std::string type() const override { return "nfw"; }
  void add_deflections(const double* x, const double* y, std::size_t n, double* alpha_x,
                       double* alpha_y) const override;
  void add_convergence(const double* x, const double* y, std::size_t n,
                       double* kappa) const override;
  bool add_potential(const double* x, const double* y, std::size_t n,
                     double* psi) const override;

 private:
  double centre_x_, centre_y_, kappa_s_, rs_;
};

class NfwElliptical final : public MassProfile {
 public:
  // `settings`: the Gaussians valid everywhere (the paper's). `window` > 0: deflections are
  // wanted only within that distance of the centre (arcsec), so the series serves them when it
  // can, and the Gaussians are built only if a ray outside the window asks for them; when the
  // series cannot serve the window, `window_settings` (if given) replace `settings` (a
  // decomposition fitted inside the window: DecompositionSettings::nfw_window).
  NfwElliptical(double centre_x, double centre_y, double q, double phi, double kappa_s,
                double scale_radius, const DecompositionSettings& settings, double window = 0.0,
                const std::optional<DecompositionSettings>& window_settings = std::nullopt);
  std::string type() const override { return "nfw"; }
  void add_deflections(const double* x, const double* y, std::size_t n, double* alpha_x,
                       double* alpha_y) const override;
  // The exact 2 kappa_s F(R/r_s), not the Gaussian sum.
  void add_convergence(const double* x, const double* y, std::size_t n,
                       double* kappa) const override;
  const GaussianDecomposition& decomposition() const { return gaussians().decomposition; }
  // True when the deflections inside the window come from the series.
  bool uses_series() const { return series_.usable(); }
  const NfwSeries& series() const { return series_; }

 private:
  struct Gaussians {
    GaussianDecomposition decomposition;
    GaussianSum sum;
  };
  const Gaussians& gaussians() const;  // built once, on first use (thread-safe)

  double centre_x_, centre_y_, cos_phi_, sin_phi_, q_, phi_;
  NfwRadial radial_;
  DecompositionSettings settings_;
  NfwSeries series_;
  mutable std::once_flag gaussians_built_;
  mutable std::unique_ptr<Gaussians> gaussians_;
};

// q == 1: NfwSpherical; otherwise NfwElliptical with these arguments.
MassProfilePtr make_nfw(double centre_x, double centre_y, double q, double phi, double kappa_s,
                        double scale_radius, const DecompositionSettings& settings,
                        double window = 0.0,
                        const std::optional<DecompositionSettings>& window_settings = std::nullopt);

}  // namespace sublens::profiles
