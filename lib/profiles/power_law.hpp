// Elliptical power law (EPL), PyAutoLens "EllPowerLaw" parameterisation (notes/pyautolens.md §2.1).
//
// Convergence, with the major-axis radius R_ell = sqrt(x'^2 + y'^2/q^2) in the profile frame:
//   kappa = (3 - gamma)/(1 + q) * thetaE^(gamma-1) * R_ell^(1-gamma),   t = gamma - 1.
// In Tessore & Metcalf (2015, A&A 580, A79; TM) form this is kappa = (2-t)/2 (b/R)^t with the
// minor-axis radius R = sqrt(q^2 x'^2 + y'^2) = q R_ell and b^t = 2 (q thetaE)^t / (1+q).
// Deflection (TM eq. 13 and the recurrence of their eq. 29), alpha = alpha_x' + i alpha_y':
//   alpha = 2 b^t/(1+q) R^(1-t) Omega(phi),   e^{i phi} = (q x' + i y')/R,
//   Omega = sum_n Omega_n, Omega_0 = e^{i phi},
//   Omega_n = -f e^{2 i phi} (2n - (2-t))/(2n + (2-t)) Omega_{n-1},   f = (1-q)/(1+q).
// |Omega_n| <= f^n for every ray, so one fixed term count per profile (PowerLawSettings) makes the
// series branch-free and vectorisable; it is summed by Horner's rule in w = -f e^{2 i phi}.
// Potential (TM eq. 15, Euler's theorem for a degree 2-t homogeneous function):
//   psi = (x' alpha_x' + y' alpha_y') / (2 - t).
// Units: arcsec in, arcsec out; kappa dimensionless.
// Valid range: 1 <= gamma <= 3, 0 < q <= 1. gamma = 3 is the point-mass limit (kappa = 0 off
// the centre, finite deflection, no finite potential: add_potential returns false).
// Singular point: the centre. Points with R_ell below settings.radial_minimum (1e-8", as
// PyAutoLens) are moved out radially to it (the centre itself to (radial_minimum, 0)).
#pragma once

#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/numerics.hpp"
#include "geometry/ellipse.hpp"
#include "profiles/profile.hpp"
#include "profiles/vector_math.hpp"

namespace sublens::profiles {

// Numerical settings of the power-law family (TM series, O'Riordan Pfaff series).
struct PowerLawSettings {
  // Truncation: the tail of a series bounded by f^n is at most f^N / (1 - f) <= tolerance.
  double series_tolerance = core::Numerics{}.series_tolerance;
  // Largest term count; reached only for q < ~0.002 where accuracy then degrades gracefully.
  int max_series_terms = 20000;
  // Radii (R_ell, arcsec) below this are moved out to it (PyAutoLens radial_minimum, 1e-8").
  double radial_minimum = 1e-8;

  static PowerLawSettings from(const core::Numerics& numerics) {
    PowerLawSettings settings;
    settings.series_tolerance = numerics.series_tolerance;
    return settings;
  }
};

namespace detail {

// Rays are processed in blocks so that every inner loop runs over the block (vectorises).
inline constexpr std::size_t kRayBlock = 256;

// Number of terms N of a series whose n-th term is bounded by ratio^n, so that the tail
// ratio^N / (1 - ratio) <= tolerance (at least 1, at most max_terms).
int series_terms(double ratio, double tolerance, int max_terms);

// Moves points closer than radial_minimum (in R_ell = sqrt(x'^2 + y'^2/q^2)) out to it along
// their direction; the centre (R_ell^2 < 1e-200, where vsqrt's guess would fail on subnormals)
// goes to (radial_minimum, 0). Branch-free.
[[gnu::always_inline]] inline void relocate_to_radial_minimum(double& xp, double& yp, double q,
                                                              double radial_minimum) {
  const double ell2 = xp * xp + yp * yp / (q * q);
  const double min2 = radial_minimum * radial_minimum;
  const bool inside = ell2 < min2;
  const bool centre = ell2 < 1e-200;
  const double scale = inside && !centre ? radial_minimum / vsqrt(centre ? 1.0 : ell2) : 1.0;
  xp = centre ? radial_minimum : xp * scale;
  yp = centre ? 0.0 : yp * scale;
}

}  // namespace detail

class PowerLaw final : public MassProfile {
 public:
  // slope is the 3-D density slope gamma (2 = isothermal); phi in degrees CCW from +x.
  PowerLaw(double centre_x, double centre_y, double q, double phi_degrees, double einstein_radius,
           double slope, const PowerLawSettings& settings = {});

  std::string type() const override { return "power_law"; }
  void add_deflections(const double* x, const double* y, std::size_t n, double* alpha_x,
                       double* alpha_y) const override;
  void add_convergence(const double* x, const double* y, std::size_t n,
                       double* kappa) const override;
  bool add_potential(const double* x, const double* y, std::size_t n,
                     double* psi) const override;

  double einstein_radius() const { return einstein_radius_; }
  double slope() const { return slope_; }
  const geometry::EllipseFrame& frame() const { return frame_; }
  int series_terms() const { return static_cast<int>(coefficients_.size()); }

 private:
  // Profile-frame deflections of one block (arrays of length m).
  void frame_deflections(const double* x, const double* y, std::size_t m, double* xp, double* yp,
                         double* ax, double* ay) const;

  geometry::EllipseFrame frame_;
  double einstein_radius_, slope_;
  PowerLawSettings settings_;
  double t_;                           // 2-D slope gamma - 1
  double f_;                           // (1 - q)/(1 + q)
  double deflection_scale_;            // 2 b^t/(1+q) = 4 (q thetaE)^t/(1+q)^2
  double convergence_scale_;           // (3 - gamma)/(1+q) thetaE^t
  std::vector<double> coefficients_;   // a_n = prod_k (2k-(2-t))/(2k+(2-t)), Omega = e^{i phi} sum a_n w^n
};

}  // namespace sublens::profiles
