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

namespace {

// One pass of the double series over 32 rays: four 8-lane chains kept in registers (arrays of
// vectors indexed in loops were spilled to the stack by GCC 12, 3x slower).
[[gnu::always_inline]] inline void series_pass(const double* w, const double* log_x, const double* vr,
                                               const double* vi, double* tr, double* ti, int terms_v,
                                               const double* coefficients, const int* offsets,
                                               const int* p_count, const int* q_count) {
  Lanes w0, w1, w2, w3, l0, l1, l2, l3, vr0, vr1, vr2, vr3, vi0, vi1, vi2, vi3;
  std::memcpy(&w0, w, sizeof(Lanes));
  std::memcpy(&w1, w + kLanes, sizeof(Lanes));
  std::memcpy(&w2, w + 2 * kLanes, sizeof(Lanes));
  std::memcpy(&w3, w + 3 * kLanes, sizeof(Lanes));
  std::memcpy(&l0, log_x, sizeof(Lanes));
  std::memcpy(&l1, log_x + kLanes, sizeof(Lanes));
  std::memcpy(&l2, log_x + 2 * kLanes, sizeof(Lanes));
  std::memcpy(&l3, log_x + 3 * kLanes, sizeof(Lanes));
  std::memcpy(&vr0, vr, sizeof(Lanes));
  std::memcpy(&vr1, vr + kLanes, sizeof(Lanes));
  std::memcpy(&vr2, vr + 2 * kLanes, sizeof(Lanes));
  std::memcpy(&vr3, vr + 3 * kLanes, sizeof(Lanes));
  std::memcpy(&vi0, vi, sizeof(Lanes));
  std::memcpy(&vi1, vi + kLanes, sizeof(Lanes));
  std::memcpy(&vi2, vi + 2 * kLanes, sizeof(Lanes));
  std::memcpy(&vi3, vi + 3 * kLanes, sizeof(Lanes));
  Lanes tr0{}, tr1{}, tr2{}, tr3{}, ti0{}, ti1{}, ti2{}, ti3{};
  for (int n = terms_v - 1; n >= 0; --n) {
    const double* cp = coefficients + offsets[n];
    const int kp = p_count[n], kq = q_count[n];
    const double* cq = cp + kp;
    // p_n(w) and q_n(w) by Horner in w.
    const double p_top = kp > 0 ? cp[kp - 1] : 0.0, q_top = kq > 0 ? cq[kq - 1] : 0.0;
    Lanes p0 = Lanes{} + p_top, p1 = p0, p2 = p0, p3 = p0;
    Lanes q0 = Lanes{} + q_top, q1 = q0, q2 = q0, q3 = q0;
    for (int k = kp - 2; k >= 0; --k) {
      const double c = cp[k];
      p0 = p0 * w0 + c;
      p1 = p1 * w1 + c;
      p2 = p2 * w2 + c;
      p3 = p3 * w3 + c;
    }
    for (int k = kq - 2; k >= 0; --k) {
      const double c = cq[k];
      q0 = q0 * w0 + c;
      q1 = q1 * w1 + c;
      q2 = q2 * w2 + c;
      q3 = q3 * w3 + c;
    }
    p0 += l0 * q0;
    p1 += l1 * q1;
    p2 += l2 * q2;
    p3 += l3 * q3;
    // T = T v + (p_n + ln X q_n), complex.
    Lanes re;
    re = tr0 * vr0 - ti0 * vi0 + p0, ti0 = tr0 * vi0 + ti0 * vr0, tr0 = re;
    re = tr1 * vr1 - ti1 * vi1 + p1, ti1 = tr1 * vi1 + ti1 * vr1, tr1 = re;
    re = tr2 * vr2 - ti2 * vi2 + p2, ti2 = tr2 * vi2 + ti2 * vr2, tr2 = re;
    re = tr3 * vr3 - ti3 * vi3 + p3, ti3 = tr3 * vi3 + ti3 * vr3, tr3 = re;
  }
  std::memcpy(tr, &tr0, sizeof(Lanes));
  std::memcpy(tr + kLanes, &tr1, sizeof(Lanes));
  std::memcpy(tr + 2 * kLanes, &tr2, sizeof(Lanes));
  std::memcpy(tr + 3 * kLanes, &tr3, sizeof(Lanes));
  std::memcpy(ti, &ti0, sizeof(Lanes));
  std::memcpy(ti + kLanes, &ti1, sizeof(Lanes));
  std::memcpy(ti + 2 * kLanes, &ti2, sizeof(Lanes));
  std::memcpy(ti + 3 * kLanes, &ti3, sizeof(Lanes));
}

}  // namespace

void NfwSeries::frame_block(const double (&xp_in)[kBlock], const double (&yp_in)[kBlock],
                            double (&axp)[kBlock], double (&ayp)[kBlock]) const {
  const double q = q_, cq = (1.0 - q) * (1.0 + q) / (q * q);
  const double inv_rho2 = 1.0 / (q * q * rs_ * rs_);  // w = R^2/(q r_s)^2
  const double scale = 4.0 * kappa_s_ / q;          // alpha* = (2/(q z)) 2 kappa_s g R^2 T
  alignas(64) double xp[kBlock], yp[kBlock], rho2[kBlock], big_r2[kBlock], w[kBlock], log_x[kBlock];
  alignas(64) double vr[kBlock], vi[kBlock], gr[kBlock], gi[kBlock], tr[kBlock], ti[kBlock];
  for (std::size_t j = 0; j < kBlock; ++j) {
    double u = xp_in[j], v = yp_in[j];
    detail::relocate_to_radial_minimum(u, v, q, kNfwRadialMinimum);
    xp[j] = u;
    yp[j] = v;
    rho2[j] = u * u + v * v;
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
  for (std::size_t j0 = 0; j0 < kBlock; j0 += kChains * kLanes) {
    series_pass(w + j0, log_x + j0, vr + j0, vi + j0, tr + j0, ti + j0, v_terms(), coefficients_.data(),
                offsets_.data(), p_count_.data(), q_count_.data());
  }
  for (std::size_t j = 0; j < kBlock; ++j) {
    // S/R^2 = 2 kappa_s g T; alpha = (2/q) conj(S) z/|z|^2.
    const double sr = big_r2[j] * (gr[j] * tr[j] - gi[j] * ti[j]);
    const double si = big_r2[j] * (gr[j] * ti[j] + gi[j] * tr[j]);
    const double k = scale / rho2[j];
    axp[j] = k * (sr * xp[j] + si * yp[j]);
    ayp[j] = k * (sr * yp[j] - si * xp[j]);
  }
}

void NfwSeries::frame_deflections(const double* xp, const double* yp, std::size_t n, double* axp,
                                  double* ayp) const {
  alignas(64) double bx[kBlock], by[kBlock], bax[kBlock], bay[kBlock];
  for (std::size_t start = 0; start < n; start += kBlock) {
    const std::size_t m = std::min(kBlock, n - start);
    // Short blocks are padded with a point on the major axis inside the window.
    for (std::size_t j = 0; j < kBlock; ++j) {
      bx[j] = j < m ? xp[start + j] : 0.5 * x_max_ * rs_;
      by[j] = j < m ? yp[start + j] : 0.0;
    }
    frame_block(bx, by, bax, bay);
    std::copy(bax, bax + m, axp + start);
    std::copy(bay, bay + m, ayp + start);
  }
}

}  // namespace sublens::profiles
