#include "profiles/nfw.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <utility>
#include <vector>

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

double nfw_g(double x) {
  if (x < 1.0 - kNfwTaylorWindow) {
    // ln(X/2) + arccosh(1/X)/s with s = sqrt(1 - X^2) cancels to O(X^2 ln X) at small X (all
    // digits lost by X ~ 1e-8); with arccosh(1/X) = ln(2/X) + ln((1 + s)/2) and 1 - s =
    // X^2/(1 + s) the two O(X^2) terms come out directly.
    const double s = std::sqrt((1.0 - x) * (1.0 + x));
    const double x2 = x * x;
    return (std::log(2.0 / x) * x2 / (1.0 + s) + std::log1p(-0.5 * x2 / (1.0 + s))) / s;
  }
  return std::log(0.5 * x) + nfw_G(x);
}

double nfw_deflection_kernel_direct(double t) {
  const double x = std::sqrt(t);
  return nfw_g(x) / t;
}

namespace {

// Cubic Hermite cells over t in [2^kMinExponent, 2^kMaxExponent): cell (e, j) spans mantissas
// m in [1 + j/K, 1 + (j+1)/K) of t = 2^e m, in the local coordinate u = (m - 1) K - j. The
// slopes come from the identity d(g/t)/dt = (F(X)/2 - g/t)/t (g' = X F, the mass-convergence
// relation), so the interpolant is C1 and exact at every node.
class NfwDeflectionTable {
 public:
  static constexpr int kMinExponent = -44, kMaxExponent = 44, kCellBits = 9;
  static constexpr int kCells = 1 << kCellBits;
  static constexpr double kFractionScale = 1.0 / double(std::uint64_t(1) << (52 - kCellBits));

  NfwDeflectionTable() : coefficients_(std::size_t(kMaxExponent - kMinExponent) * kCells * 4) {
    auto value_and_slope = [](double t) {
      const double f = nfw_deflection_kernel_direct(t);
      return std::pair{f, (0.5 * nfw_F(std::sqrt(t)) - f) / t};
    };
    for (int e = kMinExponent; e < kMaxExponent; ++e) {
      const double binade = std::ldexp(1.0, e), width = binade / kCells;
      auto [f0, d0] = value_and_slope(binade);
      for (int j = 0; j < kCells; ++j) {
        const auto [f1, d1] = value_and_slope(binade + (j + 1) * width);
        const double s0 = d0 * width, s1 = d1 * width;  // slopes per unit u
        double* c = &coefficients_[(std::size_t(e - kMinExponent) * kCells + j) * 4];
        c[0] = f0;
        c[1] = s0;
        c[2] = 3.0 * (f1 - f0) - 2.0 * s0 - s1;
        c[3] = 2.0 * (f0 - f1) + s0 + s1;
        f0 = f1;
        d0 = d1;
      }
    }
  }

  double operator()(double t) const {
    std::uint64_t bits;
    std::memcpy(&bits, &t, sizeof bits);
    const int exponent = int(bits >> 52) - 1023;  // t > 0 and normal here
    if (exponent < kMinExponent || exponent >= kMaxExponent) return nfw_deflection_kernel_direct(t);
    const std::uint64_t cell_and_fraction = bits & ((std::uint64_t(1) << 52) - 1);
    const std::uint64_t cell = cell_and_fraction >> (52 - kCellBits);
    const double u = double(cell_and_fraction & ((std::uint64_t(1) << (52 - kCellBits)) - 1)) *
                     kFractionScale;
    const double* c = &coefficients_[(std::size_t(exponent - kMinExponent) * kCells + cell) * 4];
    return c[0] + u * (c[1] + u * (c[2] + u * c[3]));
  }

 private:
  std::vector<double> coefficients_;
};

const NfwDeflectionTable& nfw_deflection_table() {
  static const NfwDeflectionTable table;  // thread-safe initialisation (C++11 statics)
  return table;
}

}  // namespace

double nfw_deflection_kernel(double t) { return nfw_deflection_table()(t); }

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
  // |alpha| = 4 kappa_s r_s g(X)/X along (dx, dy)/r, i.e. 4 kappa_s (g/X^2) (dx, dy).
  const auto& kernel = nfw_deflection_table();
  const double inverse_rs2 = 1.0 / (rs_ * rs_), scale = 4.0 * kappa_s_;
  const double r2_minimum = kNfwRadialMinimum * kNfwRadialMinimum;
  for (std::size_t i = 0; i < n; ++i) {
    const double dx = x[i] - centre_x_, dy = y[i] - centre_y_;
    const double factor = scale * kernel(std::max(dx * dx + dy * dy, r2_minimum) * inverse_rs2);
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
