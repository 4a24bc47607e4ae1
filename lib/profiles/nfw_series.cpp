// The ray loops vectorise only without errno on sqrt and with GCC's dynamic cost model (as
// broken_power_law.cpp): set for this file only, before any header.
#pragma GCC optimize("no-math-errno", "vect-cost-model=dynamic")

#include "profiles/nfw_series.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "profiles/nfw.hpp"
#include "profiles/power_law.hpp"
#include "profiles/vector_math.hpp"

namespace sublens::profiles {

namespace {

constexpr int kMax = kNfwSeriesMax;
constexpr std::size_t kBlock = kNfwSeriesBlock;
using Lanes = double __attribute__((vector_size(64)));
constexpr std::size_t kLanes = sizeof(Lanes) / sizeof(double);
// Independent 8-lane Horner chains per pass: enough to hide the multiply-add latency.
constexpr std::size_t kChains = 4;
static_assert(kBlock % (kChains * kLanes) == 0, "a block is a whole number of passes");

NfwSeriesTable make_table() {
  // Power series in w of the pieces of F (header), in long double.
  long double b[kMax + 1];  // (1-w)^(-1/2) = sum b_k w^k, b_k = (1/2)_k/k!
  b[0] = 1.0L;
  for (int k = 1; k <= kMax; ++k) b[k] = b[k - 1] * (k - 0.5L) / k;
  // h = ln(1 + s_w): dh/dw = -(1/s_w - 1)/(2w) = -1/2 sum_k b_(k+1) w^k, h(0) = ln 2.
  long double h[kMax];
  h[0] = 0.693147180559945309417232121458176568L;
  for (int m = 1; m < kMax; ++m) h[m] = -b[m] / (2.0L * m);
  // F = A + ln X B: A = (ln(1+s_w)/s_w - 1)/(1 - w), B = -(1-w)^(-3/2).
  long double alpha[kMax], beta[kMax];
  long double partial = 0.0L;
  for (int k = 0; k < kMax; ++k) {
    long double hb = 0.0L;  // ln(1+s_w)/s_w = h (1-w)^(-1/2)
    for (int j = 0; j <= k; ++j) hb += h[j] * b[k - j];
    if (k == 0) hb -= 1.0L;
    partial += hb;  // dividing by 1 - w: partial sums
    alpha[k] = partial;
    beta[k] = k == 0 ? -1.0L : beta[k - 1] * (k + 0.5L) / k;
  }
  NfwSeriesTable table;
  for (int k = 0; k < kMax; ++k) {
    table.alpha.push_back(static_cast<double>(alpha[k]));
    table.beta.push_back(static_cast<double>(beta[k]));
  }
  // a_n(-2k) and d/de a_n(-2k-e) at e = 0; a_n(t) = prod_{j<n} (j + t/2)/(j + 2 - t/2).
  table.p.assign(static_cast<std::size_t>(kMax) * kMax, 0.0);
  table.q.assign(static_cast<std::size_t>(kMax) * kMax, 0.0);
  for (int k = 0; k < kMax; ++k) {
    const long double two_k2 = 2.0L * k + 2.0L;
    long double a = 1.0L, log_derivative = 0.0L, others = 0.0L;
    for (int n = 0; n < kMax; ++n) {
      long double an, dn;
      if (n <= k) {
        an = a;
        dn = a * log_derivative;
      } else {
        // The factor j = k is (-e/2)/(2k + 2 + e/2): its derivative times the other factors.
        an = 0.0L;
        dn = -others / (2.0L * two_k2);
      }
      const std::size_t at = static_cast<std::size_t>(k) * kMax + n;
      table.p[at] = static_cast<double>((alpha[k] / two_k2 - beta[k] / (two_k2 * two_k2)) * an + beta[k] / two_k2 * dn);
      table.q[at] = static_cast<double>(beta[k] / two_k2 * an);
      const int j = n;  // the factor that takes a_n to a_(n+1)
      const long double factor = static_cast<long double>(j - k) / (j + 2 + k);
      if (j < k) {
        a *= factor;
        log_derivative += -0.5L / (j - k) - 0.5L / (j + 2 + k);
      } else if (j == k) {
        others = a;
      } else {
        others *= factor;
      }
    }
  }
  return table;
}

}  // namespace

const NfwSeriesTable& nfw_series_table() {
  static const NfwSeriesTable table = make_table();
  return table;
}

NfwSeries::NfwSeries(double q, double kappa_s, double scale_radius, double x_max, double tolerance,
                     int max_terms)
    : q_(q), kappa_s_(kappa_s), rs_(scale_radius), x_max_(x_max) {
  if (!(x_max > 0.0 && x_max < 1.0) || !(q > 0.0 && q < 1.0)) return;
  const NfwSeriesTable& table = nfw_series_table();
  const double w_max = x_max * x_max, f = (1.0 - q) / (1.0 + q);
  // |T| >= ~0.09 + |ln X|/2 (T = g(X)/X^2 at q = 1), so a term's relative size is at most
  // (11 |cP| + 2 |cQ|) w_max^k f^n.
  double fn = 1.0;
  int last_n = -1;
  std::vector<int> kp(kMax, 0), kq(kMax, 0);
  for (int n = 0; n < kMax; ++n, fn *= f) {
    double wk = 1.0;
    for (int k = 0; k < kMax; ++k, wk *= w_max) {
      const std::size_t at = static_cast<std::size_t>(k) * kMax + n;
      if (11.0 * std::abs(table.p[at]) * wk * fn > tolerance) kp[n] = k + 1;
      if (2.0 * std::abs(table.q[at]) * wk * fn > tolerance) kq[n] = k + 1;
    }
    if (kp[n] > 0 || kq[n] > 0) last_n = n;
  }
  int total = 0;
  for (int n = 0; n <= last_n; ++n) total += kp[n] + kq[n];
  // A term kept at the table's edge means the truncation is not reached inside it.
  const bool edge = last_n == kMax - 1 || *std::max_element(kp.begin(), kp.end()) == kMax ||
                    *std::max_element(kq.begin(), kq.end()) == kMax;
  if (last_n < 0 || edge || total > max_terms) return;
  for (int n = 0; n <= last_n; ++n) {
    offsets_.push_back(static_cast<int>(coefficients_.size()));
    p_count_.push_back(kp[n]);
    q_count_.push_back(kq[n]);
    for (int k = 0; k < kp[n]; ++k) coefficients_.push_back(table.p[static_cast<std::size_t>(k) * kMax + n]);
    for (int k = 0; k < kq[n]; ++k) coefficients_.push_back(table.q[static_cast<std::size_t>(k) * kMax + n]);
  }
  offsets_.push_back(static_cast<int>(coefficients_.size()));
  usable_ = true;
}

bool NfwSeries::covers(const double* xp, const double* yp, std::size_t n) const {
  // A hair of slack so that rays exactly at the window (its farthest ray) stay inside: the
  // truncation's margin covers it.
  const double limit = (1.0 + 1e-9) * x_max_ * x_max_ * rs_ * rs_;
  const double inv_q2 = 1.0 / (q_ * q_);
  bool inside = true;
  for (std::size_t j = 0; j < n; ++j) inside &= xp[j] * xp[j] + yp[j] * yp[j] * inv_q2 <= limit;
  return inside;
}

void NfwSeries::frame_deflections(const double* xp_in, const double* yp_in, std::size_t n, double* axp,
                                  double* ayp) const {
  const double q = q_, cq = (1.0 - q) * (1.0 + q) / (q * q);
  const double inv_rho2 = 1.0 / (q * q * rs_ * rs_);  // w = R^2/(q r_s)^2
  const double scale = 4.0 * kappa_s_ / q;          // alpha* = (2/(q z)) 2 kappa_s g R^2 T
  const int terms_v = v_terms();
  const double* coefficients = coefficients_.data();
  alignas(64) double xp[kBlock], yp[kBlock], rho2[kBlock], big_r2[kBlock], w[kBlock], log_x[kBlock];
  alignas(64) double vr[kBlock], vi[kBlock], gr[kBlock], gi[kBlock], tr[kBlock], ti[kBlock];
  for (std::size_t start = 0; start < n; start += kBlock) {
    const std::size_t m = std::min(kBlock, n - start);
    for (std::size_t j = 0; j < kBlock; ++j) {
      // Short blocks are padded with a point on the major axis inside the window.
      double u = j < m ? xp_in[start + j] : 0.5 * x_max_ * rs_;
      double v = j < m ? yp_in[start + j] : 0.0;
      detail::relocate_to_radial_minimum(u, v, q, kNfwRadialMinimum);
      xp[j] = u;
      yp[j] = v;
      const double p2 = u * u + v * v;
      rho2[j] = p2;
      big_r2[j] = q * q * u * u + v * v;
      w[j] = big_r2[j] * inv_rho2;
    }
    for (std::size_t j = 0; j < kBlock; ++j) log_x[j] = 0.5 * detail::vlog(w[j]);
    for (std::size_t j = 0; j < kBlock; ++j) {
      // zeta(R) = R^2 base, base = ((1-q^2)/q^2) conj(z)^2/|z|^4.
      const double u = xp[j], v = yp[j];
      const double b = cq / (rho2[j] * rho2[j]);
      detail::pfaff_argument(big_r2[j], b * (u * u - v * v), b * (-2.0 * u * v), vr[j], vi[j], gr[j], gi[j]);
    }
    // T = sum_n v^n [p_n(w) + ln X q_n(w)], Horner in v outside, in w inside.
    for (std::size_t j0 = 0; j0 < kBlock; j0 += kChains * kLanes) {
      Lanes lw[kChains], ll[kChains], lvr[kChains], lvi[kChains], ltr[kChains], lti[kChains];
      for (std::size_t c = 0; c < kChains; ++c) {
        const std::size_t at = j0 + c * kLanes;
        std::memcpy(&lw[c], w + at, sizeof(Lanes));
        std::memcpy(&ll[c], log_x + at, sizeof(Lanes));
        std::memcpy(&lvr[c], vr + at, sizeof(Lanes));
        std::memcpy(&lvi[c], vi + at, sizeof(Lanes));
        ltr[c] = Lanes{};
        lti[c] = Lanes{};
      }
      for (int nv = terms_v - 1; nv >= 0; --nv) {
        const double* cp = coefficients + offsets_[nv];
        const int kp = p_count_[nv], kq = q_count_[nv];
        const double* cqv = cp + kp;
        Lanes p[kChains], pq[kChains];
        for (std::size_t c = 0; c < kChains; ++c) {
          p[c] = Lanes{} + (kp > 0 ? cp[kp - 1] : 0.0);
          pq[c] = Lanes{} + (kq > 0 ? cqv[kq - 1] : 0.0);
        }
        for (int k = kp - 2; k >= 0; --k) {
          const double ck = cp[k];
          for (std::size_t c = 0; c < kChains; ++c) p[c] = p[c] * lw[c] + ck;
        }
        for (int k = kq - 2; k >= 0; --k) {
          const double ck = cqv[k];
          for (std::size_t c = 0; c < kChains; ++c) pq[c] = pq[c] * lw[c] + ck;
        }
        for (std::size_t c = 0; c < kChains; ++c) {
          const Lanes coefficient = p[c] + ll[c] * pq[c];
          const Lanes re = ltr[c] * lvr[c] - lti[c] * lvi[c] + coefficient;
          lti[c] = ltr[c] * lvi[c] + lti[c] * lvr[c];
          ltr[c] = re;
        }
      }
      for (std::size_t c = 0; c < kChains; ++c) {
        std::memcpy(tr + j0 + c * kLanes, &ltr[c], sizeof(Lanes));
        std::memcpy(ti + j0 + c * kLanes, &lti[c], sizeof(Lanes));
      }
    }
    for (std::size_t j = 0; j < m; ++j) {
      // S/R^2 = 2 kappa_s g T; alpha = (2/q) conj(S) z/|z|^2.
      const double sr = big_r2[j] * (gr[j] * tr[j] - gi[j] * ti[j]);
      const double si = big_r2[j] * (gr[j] * ti[j] + gi[j] * tr[j]);
      const double k = scale / rho2[j];
      axp[start + j] = k * (sr * xp[j] + si * yp[j]);
      ayp[start + j] = k * (sr * yp[j] - si * xp[j]);
    }
  }
}

}  // namespace sublens::profiles
