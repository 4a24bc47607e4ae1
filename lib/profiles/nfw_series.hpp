// Exact deflection of the elliptical NFW inside its scale radius, by a double series (no
// Gaussian decomposition): the fast path of NfwElliptical where the rays are known to lie
// within X = R/r_s < 1 (ProfileContext::deflection_window; Table 2's r_s of 10-50" against a
// ~4" window gives X <= 0.5).
//
// Homoeoidal deflection (O'Riordan, Warren & Mortlock 2021 eqs. 18-19; the outside shells pull
// nothing), minor-axis radius R = sqrt(q^2 x'^2 + y'^2), z = x' + i y':
//   alpha* = (2/(q z)) S,  S = int_0^R kappa(r) r (1 - zeta(r))^(-1/2) dr,
//   zeta(r) = ((1-q^2)/q^2) r^2/z^2.
// A power law kappa = R^-t gives (the eBPL's series, broken_power_law.hpp)
//   S = R^(2-t)/(2-t) (2/(1+s)) sum_n a_n(t) v^n,  a_n(t) = prod_{j<n} (j + t/2)/(j + 2 - t/2),
//   s = sqrt(1 - zeta(R)),  v = -zeta(R)/(1+s)^2,  |v| <= f = (1-q)/(1+q).
// The NFW (nfw.hpp: kappa = 2 kappa_s F(X), X = R/(q r_s) the major-axis X) has, with w = X^2,
//   F = A(w) + ln X B(w),  A = [ln(1+s_w)/s_w - 1]/(1-w),  B = -(1-w)^(-3/2),  s_w = sqrt(1-w)
// (from G = arccosh(1/X)/sqrt(1-X^2) = [ln(1+s_w) - ln X]/s_w), both power series in w of
// radius 1: F = sum_k (alpha_k + beta_k ln X) X^2k. Each X^2k is a power law of slope
// t = -2k (a_n terminates at n = k: the polynomial interior field of a homoeoid), each
// X^2k ln X its derivative in t. Collecting,
//   S = 2 kappa_s (2/(1+s)) R^2 sum_{k,n} w^k v^n [cP_kn + ln X cQ_kn],
//   cQ_kn = beta_k a_n(-2k)/(2k+2),
//   cP_kn = (alpha_k/(2k+2) - beta_k/(2k+2)^2) a_n(-2k) + beta_k/(2k+2) d/de a_n(-2k-e)|_0.
// The coefficients depend on nothing but (k, n): one table, computed once in long double. A
// profile keeps the terms above a relative tolerance for its largest w and f = (1-q)/(1+q).
// Accuracy: ~1e-13 relative against Keeton's quadrature (tests/unit/profiles/nfw_test.cpp).
// Cost: ~100-400 multiply-adds per ray for Table 2's priors, against 2 x 12-15 Faddeeva calls.
#pragma once

#include <cstddef>
#include <vector>

namespace sublens::profiles {

// The dimensionless table above: alpha_k, beta_k and cP, cQ for k, n < kNfwSeriesMax.
constexpr int kNfwSeriesMax = 96;
// Rays per block of the evaluation (a multiple of 32: 4 chains of 8 lanes).
constexpr std::size_t kNfwSeriesBlock = 64;
struct NfwSeriesTable {
  std::vector<double> alpha, beta;  // F = sum_k (alpha_k + beta_k ln X) X^2k
  std::vector<double> p, q;         // cP_kn, cQ_kn at [k * kNfwSeriesMax + n]
};
const NfwSeriesTable& nfw_series_table();

// The truncated series for one profile (frame quantities only: the caller rotates).
class NfwSeries {
 public:
  NfwSeries() = default;
  // Terms for rays with X = R_major/r_s <= x_max, relative truncation `tolerance`; usable()
  // is false when that would need more than `max_terms` coefficients (or x_max >= 1).
  NfwSeries(double q, double kappa_s, double scale_radius, double x_max,
            double tolerance = 1e-16, int max_terms = 2000);
  bool usable() const { return usable_; }
  double x_max() const { return x_max_; }
  int terms() const { return static_cast<int>(coefficients_.size()); }
  int v_terms() const { return static_cast<int>(offsets_.size()) - 1; }

  // Frame deflections (alpha_x', alpha_y') at frame points (x', y'), n of them; every point
  // must have X <= x_max (the caller checks: see covers()).
  void frame_deflections(const double* xp, const double* yp, std::size_t n, double* axp,
                         double* ayp) const;
  // The same on one full block (the caller pads), the kernel itself.
  void frame_block(const double (&xp)[kNfwSeriesBlock], const double (&yp)[kNfwSeriesBlock],
                   double (&axp)[kNfwSeriesBlock], double (&ayp)[kNfwSeriesBlock]) const;
  // True when every point has X <= x_max.
  bool covers(const double* xp, const double* yp, std::size_t n) const;

 private:
  bool usable_ = false;
  double q_ = 1, kappa_s_ = 0, rs_ = 1, x_max_ = 0;
  // Per power n of v: coefficients cP_kn (k = 0..kp_n - 1) then cQ_kn (k = 0..kq_n - 1).
  std::vector<double> coefficients_;
  std::vector<int> offsets_;  // start of n's cP in coefficients_; offsets_[N] = size
  std::vector<int> p_count_, q_count_;
};

}  // namespace sublens::profiles
