// Sersic and cored Sersic profiles, light and mass (issue 3 table; notes/pyautolens.md §4).
//
// Radius: the circularised ("eccentric") R = sqrt(q x'^2 + y'^2/q) in the profile frame, so
// effective_radius is the circular half-light radius (PyAutoLens convention, DESIGN.md §3).
//
// Sersic:       I(R) = I_e exp(-b_n [(R/R_e)^(1/n) - 1]),   intensity = I_e = I(R_e).
// Cored Sersic (Graham et al. 2003, AJ 125, 2951, eq. 5 in PyAutoLens's form):
//   I(R) = I' [1 + (r_b/R)^alpha]^(gamma/alpha) exp(-b_n [(R^alpha + r_b^alpha)/R_e^alpha]^(1/(alpha n))),
//   I' = I_b 2^(-gamma/alpha) exp(b_n (2^(1/alpha) r_b/R_e)^(1/n)),  intensity = I_b = I(r_b).
//   He et al. 2022 eq. 1 is gamma = 0, alpha = 2. r_b -> 0 gives a Sersic with I_e = I_b e^(-b_n)
//   (the cored intensity is then the central one).
// b_n: Ciotti & Bertin 1999 asymptotic series (as PyAutoLens; lenstronomy's 1.9992n - 0.3271
// differs at 1e-3..1e-2),
//   b_n = 2n - 1/3 + 4/(405 n) + 46/(25515 n^2) + 131/(1148175 n^3) - 2194697/(30690717750 n^4).
//
// Mass form: kappa = mass_to_light * I(R) (dimensionless when I is in convergence units);
// deflection by the Gaussian decomposition of the 1-D profile (profiles/gaussian_decomposition.hpp,
// paper settings: 30 Gaussians, sigma in [0.01, 50] R_e), each Gaussian with the profile's q and
// phi (the decomposition is built once per profile object, ~0.1 ms).
//
// Singular points: with gamma > 0 the cored profile diverges as R^-gamma at the centre; R is
// clipped below at kSersicRadialMinimum (PyAutoLens's radial_minimum for Sersic-type profiles).
// Valid range: n in [0.2, 10] (registry), r_b >= 0, 0 <= gamma < 2, alpha > 0.
#pragma once

#include <complex>
#include <string>

#include "profiles/gaussian.hpp"
#include "profiles/gaussian_decomposition.hpp"
#include "profiles/profile.hpp"

namespace sublens::profiles {

constexpr double kSersicRadialMinimum = 1e-6;  // arcsec

// Ciotti & Bertin (1999) b_n.
double sersic_b(double sersic_index);

struct SersicShape {
  bool cored = false;       // type cored_sersic (intensity at r_b) or sersic (intensity at R_e)
  double intensity = 0;     // I_b (cored) or I_e
  double effective_radius = 1;
  double sersic_index = 4;
  double radius_break = 0;  // cored only
  double gamma = 0;         // cored only
  double alpha = 2;         // cored only
};

// The 1-D profile I(R) with its analytic continuation (for the decomposition).
class SersicRadial final : public RadialProfile {
 public:
  explicit SersicRadial(const SersicShape& shape, double scale = 1.0);
  double value(double radius) const override;
  std::complex<double> value(std::complex<double> radius) const override;
  // out[i] += I(sqrt(radius2[i])): the light profiles' hot loop, vectorised. From R^2 the
  // plain and alpha = 2 cored forms need one log and two exps (no sqrt):
  //   (R^alpha + r_b^alpha)^(1/(alpha n)) = exp(log(R^2 + r_b^2) / (2n)) for alpha = 2.
  void add_values_from_squared(const double* radius2, std::size_t n, double* out) const;

 private:
  bool cored_;  // with a core (r_b > 0); a cored_sersic with r_b = 0 is plain in form
  double norm_;  // I' (cored) or I_e e^b (plain), times the scale
  double b_, inv_n_, log_re_;
  double log_rb_, alpha_, gamma_over_alpha_, inv_alpha_n_;
};

class SersicLight final : public LightProfile {
 public:
  SersicLight(double centre_x, double centre_y, double q, double phi, const SersicShape& shape);
  std::string type() const override { return cored_ ? "cored_sersic" : "sersic"; }
  void add_intensity(const double* x, const double* y, std::size_t n,
                     double* intensity) const override;

 private:
  bool cored_;
  double centre_x_, centre_y_, cos_phi_, sin_phi_, q_;
  SersicRadial radial_;
};

class SersicMass final : public MassProfile {
 public:
  SersicMass(double centre_x, double centre_y, double q, double phi, const SersicShape& shape,
             double mass_to_light, const DecompositionSettings& settings);
  std::string type() const override { return cored_ ? "cored_sersic" : "sersic"; }
  void add_deflections(const double* x, const double* y, std::size_t n, double* alpha_x,
                       double* alpha_y) const override;
  // The exact convergence mass_to_light * I(R), not the Gaussian sum.
  void add_convergence(const double* x, const double* y, std::size_t n,
                       double* kappa) const override;
  const GaussianDecomposition& decomposition() const { return decomposition_; }

 private:
  bool cored_;
  SersicLight light_;
  double mass_to_light_;
  GaussianDecomposition decomposition_;
  GaussianSum gaussians_;
};

}  // namespace sublens::profiles
