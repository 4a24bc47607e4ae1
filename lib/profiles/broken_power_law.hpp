// Elliptical two-dimensional broken power law (eBPL; O'Riordan, Warren & Mortlock 2021,
// MNRAS 501, 3687; He et al. 2022 eq. 2), PyAutoLens "EllPowerLawBroken" parameters
// (notes/pyautolens.md §2.2; notes/lensing-formulas.md §4).
//
// Radius: the minor-axis R = sqrt(q^2 x'^2 + y'^2) in the profile frame (O'Riordan's form; the
// paper's text writes it circularised). Slopes t1, t2 are 2-D (kappa ∝ R^-t; 1 = isothermal).
//   kappa = kB (rb/R)^t1 for R <= rb,  kB (rb/R)^t2 for R > rb.
// Normalisation (O'Riordan eq. 5): the mean kappa inside the ellipse R <= b, b = sqrt(q) thetaE
// (area pi thetaE^2), is 1. With nu = rb/b:
//   nu < 1:  kB = (2 - t1) / (2 nu^2 [1 + dt (nu^(t2-2) - 1)]),  dt = (2-t1)/(2-t2);
//   nu >= 1: kB = (2 - t1) nu^(-t1) / 2.
// (PyAutoLens writes (2-t1)/(2 nu^2) for nu >= 1, which breaks that normalisation unless
// t1 = 2; the two agree at nu = 1 and never differ inside the paper's prior rb <= 0.4".)
// Deflection (O'Riordan eqs. 18-19, 25-26), z = x' + i y', alpha* = alpha_x' - i alpha_y':
//   R <= rb: alpha* = P F(t1; R) (rb/R)^(t1-2)
//   R >  rb: alpha* = P [F(t1; rb) + dt ((rb/R)^(t2-2) F(t2; R) - F(t2; rb))],
//   P = 2 kB rb^2 / (q z (2 - t1)),  F(t; r) = 2F1(1, 2-t; 2-t/2; u),
//   u = [1 - sqrt(1 - zeta)]/2, zeta = ((1-q^2)/q^2) (r/z)^2 (principal branch).
// The plain series of F in u diverges for q < 1/3; we sum the Pfaff transform
//   F = (1-u)^-1 2F1(1, t/2; 2-t/2; v),  v = u/(u-1) = -(1-s)/(1+s),  1-u = (1+s)/2,
//   s = sqrt(1 - zeta),
// whose terms are bounded by f^n, f = (1-q)/(1+q) (|v| <= f wherever it is evaluated), so one
// fixed term count per profile serves every ray. Inner rays use u(R), never u(rb).
// The outer term is written so that t2 = 2 is regular (the removable singularity of dt):
//   dt (rb^2 kB/(2-t1)) [...] = E2 [Phi(r) F2 - Phi(rb) Fb + (F2 - 1)/eps - (Fb - 1)/eps],
//   eps = 2 - t2, Phi(r) = (r^eps - 1)/eps, (F - 1)/eps = 2/(1+s) sum_n e_n v^n,
//   e_n = (a_n(t2) - 1)/eps from expm1/atanh sums (-H_n at eps = 0).
// Potential: no closed form (not provided; add_potential returns false).
// Units: arcsec; kappa dimensionless. Valid: 0 < q <= 1, 0 <= t1 <= 2, 0 <= t2 <= 3,
// break_radius >= 0 (0: the single power law of slope t2, needs 0 < t2 < 2).
// Singular point: the centre; R_ell below settings.radial_minimum is moved out to it.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "geometry/ellipse.hpp"
#include "profiles/power_law.hpp"
#include "profiles/profile.hpp"

namespace sublens::profiles {

class BrokenPowerLaw final : public MassProfile {
 public:
  BrokenPowerLaw(double centre_x, double centre_y, double q, double phi_degrees,
                 double einstein_radius, double inner_slope, double outer_slope,
                 double break_radius, const PowerLawSettings& settings = {});

  std::string type() const override { return "broken_power_law"; }
  void add_deflections(const double* x, const double* y, std::size_t n, double* alpha_x,
                       double* alpha_y) const override;
  void add_convergence(const double* x, const double* y, std::size_t n,
                       double* kappa) const override;

  double einstein_radius() const { return einstein_radius_; }
  double inner_slope() const { return t1_; }
  double outer_slope() const { return t2_; }
  double break_radius() const { return rb_; }
  double kappa_break() const { return kappa_break_; }  // kB of O'Riordan eq. 5
  const geometry::EllipseFrame& frame() const { return frame_; }
  int series_terms() const { return static_cast<int>(inner_coefficients_.size()); }

 private:
  geometry::EllipseFrame frame_;
  double einstein_radius_, t1_, t2_, rb_;
  PowerLawSettings settings_;
  double kappa_break_ = 0;
  double inner_scale_ = 0;   // C1 = kB rb^t1/(2-t1): alpha* inner = (2/(q z)) C1 R^(2-t1) F(t1;R)
  double outer_scale_ = 0;   // E2 = eps kB rb^t2/(2-t2) = kB rb^t2 (finite at t2 = 2)
  double inner_kappa_ = 0;   // kB rb^t1
  double outer_kappa_ = 0;   // kB rb^t2
  double phi_break_ = 0;     // Phi(rb) = (rb^eps - 1)/eps
  std::vector<double> inner_coefficients_;   // a_n(t1)
  std::vector<double> outer_coefficients_;   // e_n = (a_n(t2) - 1)/eps, same length
  std::vector<double> break_coefficients_;   // outer rays' rb terms merged (constructor)
  std::shared_ptr<const PowerLaw> single_;   // break_radius = 0: the single power law
};

}  // namespace sublens::profiles
