// The light loops vectorise only with these (the errno branch of std::exp and GCC 12's "very
// cheap" -O2 cost model stop them), as in power_law.cpp.
#pragma GCC optimize("no-math-errno", "vect-cost-model=dynamic")

#include "profiles/sersic.hpp"

#include <algorithm>
#include <cmath>

#include "geometry/ellipse.hpp"
#include "profiles/vector_math.hpp"

namespace sublens::profiles {

double sersic_b(double n) {
  // Ciotti & Bertin 1999, eq. 18.
  return 2.0 * n - 1.0 / 3.0 + 4.0 / (405.0 * n) + 46.0 / (25515.0 * n * n) +
         131.0 / (1148175.0 * n * n * n) - 2194697.0 / (30690717750.0 * n * n * n * n);
}

namespace {

SersicShape scaled(SersicShape shape, double scale) {
  shape.intensity *= scale;
  return shape;
}

}  // namespace

SersicRadial::SersicRadial(const SersicShape& s, double scale)
    : cored_(s.cored && s.radius_break > 0.0), b_(sersic_b(s.sersic_index)),
      inv_n_(1.0 / s.sersic_index), log_re_(std::log(s.effective_radius)),
      log_rb_(s.radius_break > 0.0 ? std::log(s.radius_break) : 0.0), alpha_(s.alpha),
      gamma_over_alpha_(s.gamma / s.alpha), inv_alpha_n_(1.0 / (s.alpha * s.sersic_index)) {
  if (s.cored) {
    // I' = I_b 2^(-gamma/alpha) exp(b_n (2^(1/alpha) r_b / R_e)^(1/n)): I(r_b) = I_b.
    const double core_term =
        s.radius_break > 0.0
            ? std::pow(std::pow(2.0, 1.0 / s.alpha) * s.radius_break / s.effective_radius,
                       inv_n_)
            : 0.0;
    norm_ = scale * s.intensity * std::pow(2.0, -gamma_over_alpha_) * std::exp(b_ * core_term);
  } else {
    norm_ = scale * s.intensity * std::exp(b_);  // I(R_e) = I_e
  }
}

double SersicRadial::value(double radius) const {
  const double log_r = std::log(std::max(radius, kSersicRadialMinimum));
  if (!cored_) return norm_ * std::exp(-b_ * std::exp(inv_n_ * (log_r - log_re_)));
  // log(1 + (r_b/R)^alpha): (R^alpha + r_b^alpha)^(1/(alpha n)) = (R/R_e)^(1/n) (1+u)^(1/(alpha n)).
  const double log1pu = std::log1p(std::exp(alpha_ * (log_rb_ - log_r)));
  return norm_ * std::exp(gamma_over_alpha_ * log1pu -
                          b_ * std::exp(inv_n_ * (log_r - log_re_) + inv_alpha_n_ * log1pu));
}

std::complex<double> SersicRadial::value(std::complex<double> radius) const {
  // Principal logarithms: continuous in the sector 0 <= arg R < pi/4 the decomposition visits,
  // except across the genuine branch points of the cored form when alpha > 4.
  const std::complex<double> log_r = std::log(radius);
  if (!cored_) return norm_ * std::exp(-b_ * std::exp(inv_n_ * (log_r - log_re_)));
  const std::complex<double> log1pu = std::log(1.0 + std::exp(alpha_ * (log_rb_ - log_r)));
  return norm_ * std::exp(gamma_over_alpha_ * log1pu -
                          b_ * std::exp(inv_n_ * (log_r - log_re_) + inv_alpha_n_ * log1pu));
}

SersicLight::SersicLight(double centre_x, double centre_y, double q, double phi,
                         const SersicShape& shape)
    : cored_(shape.cored), centre_x_(centre_x), centre_y_(centre_y),
      cos_phi_(std::cos(phi * geometry::kDegree)), sin_phi_(std::sin(phi * geometry::kDegree)),
      q_(q), radial_(shape) {}

void SersicRadial::add_values_from_squared(const double* __restrict radius2, std::size_t n,
                                           double* __restrict out) const {
  using detail::vexp;
  using detail::vlog;
  const double min2 = kSersicRadialMinimum * kSersicRadialMinimum;
  const double half_inv_n = 0.5 * inv_n_, shift = inv_n_ * log_re_;
  // Members as locals: the loops must not reload them through `this` after each store.
  const double norm = norm_, b = b_, inv_n = inv_n_, log_re = log_re_, log_rb = log_rb_, alpha = alpha_,
               gamma_over_alpha = gamma_over_alpha_, inv_alpha_n = inv_alpha_n_;
  if (!cored_ || alpha == 2.0) {
    // The plain Sersic is the r_b = 0 case of the alpha = 2 form (and its gamma is 0).
    const double rb2 = cored_ ? std::exp(2.0 * log_rb) : 0.0;
    if (gamma_over_alpha == 0.0) {
      for (std::size_t i = 0; i < n; ++i) {
        const double r2 = radius2[i] > min2 ? radius2[i] : min2;
        out[i] += norm * vexp(-b * vexp(half_inv_n * vlog(r2 + rb2) - shift));
      }
    } else {
      // (1 + u)^(gamma/alpha) with u = r_b^2 / R^2.
      for (std::size_t i = 0; i < n; ++i) {
        const double r2 = radius2[i] > min2 ? radius2[i] : min2;
        const double log_sum = vlog(r2 + rb2);
        out[i] += norm * vexp(gamma_over_alpha * (log_sum - vlog(r2)) - b * vexp(half_inv_n * log_sum - shift));
      }
    }
  } else {
    for (std::size_t i = 0; i < n; ++i) {
      const double r2 = radius2[i] > min2 ? radius2[i] : min2;
      const double log_r = 0.5 * vlog(r2);
      const double log1pu = vlog(1.0 + vexp(alpha * (log_rb - log_r)));
      out[i] += norm * vexp(gamma_over_alpha * log1pu -
                             b * vexp(inv_n * (log_r - log_re) + inv_alpha_n * log1pu));
    }
  }
}

void SersicLight::add_intensity(const double* x, const double* y, std::size_t n,
                                double* intensity) const {
  // Blocks of rays: the circularised radius^2 sqrt(q x'^2 + y'^2/q)^2, then the profile.
  constexpr std::size_t kBlock = 256;
  double radius2[kBlock];
  const double inv_q = 1.0 / q_;
  for (std::size_t start = 0; start < n; start += kBlock) {
    const std::size_t m = std::min(kBlock, n - start);
    for (std::size_t i = 0; i < m; ++i) {
      const double dx = x[start + i] - centre_x_, dy = y[start + i] - centre_y_;
      const double xp = cos_phi_ * dx + sin_phi_ * dy;
      const double yp = -sin_phi_ * dx + cos_phi_ * dy;
      radius2[i] = q_ * xp * xp + yp * yp * inv_q;
    }
    radial_.add_values_from_squared(radius2, m, intensity + start);
  }
}

SersicMass::SersicMass(double centre_x, double centre_y, double q, double phi,
                       const SersicShape& shape, double mass_to_light,
                       const DecompositionSettings& settings)
    : cored_(shape.cored),
      light_(centre_x, centre_y, q, phi, scaled(shape, mass_to_light)),
      mass_to_light_(mass_to_light),
      decomposition_(decompose(SersicRadial(shape, mass_to_light), settings)) {
  // The decomposition is in the circularised radius, which is the Gaussian's own convention.
  std::vector<GaussianComponent> components;
  components.reserve(decomposition_.sigmas.size());
  for (std::size_t j = 0; j < decomposition_.sigmas.size(); ++j) {
    components.push_back({decomposition_.amplitudes[j], decomposition_.sigmas[j], q, phi});
  }
  gaussians_ = GaussianSum(centre_x, centre_y, components);
}

void SersicMass::add_deflections(const double* x, const double* y, std::size_t n,
                                 double* alpha_x, double* alpha_y) const {
  gaussians_.add_deflections(x, y, n, alpha_x, alpha_y);
}

void SersicMass::add_convergence(const double* x, const double* y, std::size_t n,
                                 double* kappa) const {
  light_.add_intensity(x, y, n, kappa);
}

}  // namespace sublens::profiles
