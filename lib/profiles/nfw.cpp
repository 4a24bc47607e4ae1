#include "profiles/nfw.hpp"

#include <algorithm>
#include <cmath>

#include "geometry/ellipse.hpp"

namespace sublens::profiles {

namespace {

// Taylor coefficients about X = 1 (t = X - 1), from mpmath at 40 digits:
// G(1 + t) = sum kG[k] t^k and F(1 + t) = sum kF[k] t^k, with F = (1 - G)/(t (2 + t)).
constexpr double kG[13] = {1.0,
                           -0.666666666666666666667,
                           0.466666666666666666667,
                           -0.342857142857142857143,
                           0.263492063492063492063,
                           -0.210678210678210678211,
                           0.174159174159174159174,
                           -0.147940947940947940948,
                           0.128442799031034325149,
                           -0.113472904804174154017,
                           0.101653764192463882867,
                           -0.0920952785268305526753,
                           0.0842057336928786652836};
constexpr double kF[13] = {0.333333333333333333333,
                           -0.4,
                           0.371428571428571428571,
                           -0.317460317460317460317,
                           0.264069264069264069264,
                           -0.219114219114219114219,
                           0.183527583527583527584,
                           -0.155985191279308926,
                           0.13472904804174154,
                           -0.118191406117102712,
                           0.105143342321966632,
                           -0.0946745380074226487,
                           0.086127538226071003};

double taylor(const double (&c)[13], double t) {
  double sum = c[12];
  for (int k = 11; k >= 0; --k) sum = sum * t + c[k];
  return sum;
}

}  // namespace

double nfw_G(double x) {
  const double t = x - 1.0;
  if (std::abs(t) < kNfwTaylorWindow) return taylor(kG, t);
  if (x < 1.0) return std::acosh(1.0 / x) / std::sqrt((1.0 - x) * (1.0 + x));
  return std::acos(1.0 / x) / std::sqrt((x - 1.0) * (x + 1.0));
}

double nfw_F(double x) {
  const double t = x - 1.0;
  if (std::abs(t) < kNfwTaylorWindow) return taylor(kF, t);
  return (1.0 - nfw_G(x)) / ((x - 1.0) * (x + 1.0));
}

double nfw_g(double x) { return std::log(0.5 * x) + nfw_G(x); }

double nfw_h(double x) {
  const double l = std::log(0.5 * x);
  if (x < 1.0) {
    const double a = std::acosh(1.0 / x);
    return l * l - a * a;
  }
  const double a = std::acos(1.0 / x);
  return l * l + a * a;
}

std::complex<double> nfw_F(std::complex<double> x) {
  if (x.imag() == 0.0) return nfw_F(x.real());
  // G = arccosh(1/X)/sqrt(1 - X^2) is single-valued near the positive real axis (both factors
  // change sign together across their cuts), so principal branches are safe off the axis.
  const std::complex<double> one(1.0, 0.0);
  const std::complex<double> g = std::acosh(one / x) / std::sqrt(one - x * x);
  return (one - g) / (x * x - one);
}

double NfwRadial::value(double radius) const {
  return 2.0 * kappa_s_ * nfw_F(std::max(radius, kNfwRadialMinimum) / rs_);
}

std::complex<double> NfwRadial::value(std::complex<double> radius) const {
  return 2.0 * kappa_s_ * nfw_F(radius / rs_);
}

NfwSpherical::NfwSpherical(double centre_x, double centre_y, double kappa_s, double scale_radius)
    : centre_x_(centre_x), centre_y_(centre_y), kappa_s_(kappa_s), rs_(scale_radius) {}

void NfwSpherical::add_deflections(const double* x, const double* y, std::size_t n,
                                   double* alpha_x, double* alpha_y) const {
  for (std::size_t i = 0; i < n; ++i) {
    const double dx = x[i] - centre_x_, dy = y[i] - centre_y_;
    const double r = std::max(std::hypot(dx, dy), kNfwRadialMinimum);
    const double X = r / rs_;
    // |alpha| = 4 kappa_s r_s g(X)/X, along (dx, dy)/r.
    const double factor = 4.0 * kappa_s_ * rs_ * nfw_g(X) / (X * r);
    alpha_x[i] += factor * dx;
    alpha_y[i] += factor * dy;
  }
}

void NfwSpherical::add_convergence(const double* x, const double* y, std::size_t n,
                                   double* kappa) const {
  for (std::size_t i = 0; i < n; ++i) {
    const double r = std::max(std::hypot(x[i] - centre_x_, y[i] - centre_y_), kNfwRadialMinimum);
    kappa[i] += 2.0 * kappa_s_ * nfw_F(r / rs_);
  }
}

bool NfwSpherical::add_potential(const double* x, const double* y, std::size_t n,
                                 double* psi) const {
  for (std::size_t i = 0; i < n; ++i) {
    const double r = std::max(std::hypot(x[i] - centre_x_, y[i] - centre_y_), kNfwRadialMinimum);
    psi[i] += 2.0 * kappa_s_ * rs_ * rs_ * nfw_h(r / rs_);
  }
  return true;
}

NfwElliptical::NfwElliptical(double centre_x, double centre_y, double q, double phi,
                             double kappa_s, double scale_radius,
                             const DecompositionSettings& settings, double window,
                             const std::optional<DecompositionSettings>& window_settings)
    : centre_x_(centre_x), centre_y_(centre_y), cos_phi_(std::cos(phi * geometry::kDegree)),
      sin_phi_(std::sin(phi * geometry::kDegree)), q_(q), phi_(phi), radial_(kappa_s, scale_radius),
      settings_(settings) {
  // The major-axis radius is at most distance/q; the series needs X = R/r_s < 1.
  if (window > 0.0) series_ = NfwSeries(q, kappa_s, scale_radius, window / (q * scale_radius));
  if (!series_.usable()) {
    if (window > 0.0 && window_settings) settings_ = *window_settings;
    gaussians();
  }
}

const NfwElliptical::Gaussians& NfwElliptical::gaussians() const {
  std::call_once(gaussians_built_, [this] {
    auto built = std::make_unique<Gaussians>();
    built->decomposition = decompose(radial_, settings_);
    // Decomposed in the major-axis radius; a Gaussian exp(-R^2/(2 sigma^2)) with
    // R^2 = x'^2 + y'^2/q^2 = (q x'^2 + y'^2/q)/q has circularised width sqrt(q) sigma.
    std::vector<GaussianComponent> components;
    const double to_circularised = std::sqrt(q_);
    for (std::size_t j = 0; j < built->decomposition.sigmas.size(); ++j) {
      components.push_back({built->decomposition.amplitudes[j],
                            to_circularised * built->decomposition.sigmas[j], q_, phi_});
    }
    built->sum = GaussianSum(centre_x_, centre_y_, components);
    gaussians_ = std::move(built);
  });
  return *gaussians_;
}

void NfwElliptical::add_deflections(const double* x, const double* y, std::size_t n,
                                    double* alpha_x, double* alpha_y) const {
  if (!series_.usable()) {
    gaussians().sum.add_deflections(x, y, n, alpha_x, alpha_y);
    return;
  }
  constexpr std::size_t B = kNfwSeriesBlock;
  alignas(64) double xp[B], yp[B], axp[B], ayp[B];
  for (std::size_t start = 0; start < n; start += B) {
    const std::size_t m = std::min(B, n - start);
    for (std::size_t j = 0; j < m; ++j) {
      const double dx = x[start + j] - centre_x_, dy = y[start + j] - centre_y_;
      xp[j] = cos_phi_ * dx + sin_phi_ * dy;
      yp[j] = -sin_phi_ * dx + cos_phi_ * dy;
    }
    if (!series_.covers(xp, yp, m)) {  // a ray beyond the window: this block by Gaussians
      gaussians().sum.add_deflections(x + start, y + start, m, alpha_x + start, alpha_y + start);
      continue;
    }
    // A short last block is padded with the first ray (inside the window, as just checked).
    for (std::size_t j = m; j < B; ++j) {
      xp[j] = xp[0];
      yp[j] = yp[0];
    }
    series_.frame_block(xp, yp, axp, ayp);
    for (std::size_t j = 0; j < m; ++j) {
      alpha_x[start + j] += cos_phi_ * axp[j] - sin_phi_ * ayp[j];
      alpha_y[start + j] += sin_phi_ * axp[j] + cos_phi_ * ayp[j];
    }
  }
}

void NfwElliptical::add_convergence(const double* x, const double* y, std::size_t n,
                                    double* kappa) const {
  for (std::size_t i = 0; i < n; ++i) {
    const double dx = x[i] - centre_x_, dy = y[i] - centre_y_;
    const double xp = cos_phi_ * dx + sin_phi_ * dy;
    const double yp = -sin_phi_ * dx + cos_phi_ * dy;
    kappa[i] += radial_.value(std::sqrt(xp * xp + yp * yp / (q_ * q_)));
  }
}

MassProfilePtr make_nfw(double centre_x, double centre_y, double q, double phi, double kappa_s,
                        double scale_radius, const DecompositionSettings& settings, double window,
                        const std::optional<DecompositionSettings>& window_settings) {
  if (q == 1.0) return std::make_shared<NfwSpherical>(centre_x, centre_y, kappa_s, scale_radius);
  return std::make_shared<NfwElliptical>(centre_x, centre_y, q, phi, kappa_s, scale_radius,
                                         settings, window, window_settings);
}

}  // namespace sublens::profiles
