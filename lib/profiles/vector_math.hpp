// Branch-free, vectorisable log, exp and sqrt for the profiles' inner loops over ray blocks
// (std:: versions keep an errno branch under the project's flags, which stops GCC from
// vectorising the loops). Shared by the power-law family and the Sersic light profiles.
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>

namespace sublens::profiles::detail {

// Branch-free natural log for finite x > 0 (normal numbers), a few ulp; vectorises.
// x = m 2^e with m in [sqrt(1/2), sqrt(2)); log m = 2 atanh(s), s = (m-1)/(m+1), |s| <= 0.172.
[[gnu::always_inline]] inline double vlog(double x) {
  constexpr double kLn2Hi = 6.93147180369123816490e-01;
  constexpr double kLn2Lo = 1.90821492927058770002e-10;
  const std::uint64_t bits = std::bit_cast<std::uint64_t>(x);
  std::int64_t exponent = static_cast<std::int64_t>(bits >> 52) - 1023;
  double m = std::bit_cast<double>((bits & 0x000FFFFFFFFFFFFFull) | 0x3FF0000000000000ull);
  const bool high = m > 1.41421356237309504880;
  m = high ? 0.5 * m : m;
  exponent += high ? 1 : 0;
  const double s = (m - 1.0) / (m + 1.0);
  const double s2 = s * s;
  // 2 atanh(s) = 2 s sum_k s^{2k}/(2k+1); k <= 11 leaves < 1e-18 relative.
  double p = 1.0 / 23.0;
  p = p * s2 + 1.0 / 21.0;
  p = p * s2 + 1.0 / 19.0;
  p = p * s2 + 1.0 / 17.0;
  p = p * s2 + 1.0 / 15.0;
  p = p * s2 + 1.0 / 13.0;
  p = p * s2 + 1.0 / 11.0;
  p = p * s2 + 1.0 / 9.0;
  p = p * s2 + 1.0 / 7.0;
  p = p * s2 + 1.0 / 5.0;
  p = p * s2 + 1.0 / 3.0;
  const double e = static_cast<double>(exponent);
  return e * kLn2Hi + (2.0 * s + (2.0 * s * s2 * p + e * kLn2Lo));
}

// The Cody-Waite reduction x = k ln2 + r, |r| <= ln2/2 (x clamped to [-700, 700]), k also as
// the integer for the exponent bits; shared by vexp and the eBPL's expm1 (phi_of_log).
struct ReducedExp {
  double r;
  std::int64_t k;
};
[[gnu::always_inline]] inline ReducedExp reduce_exp(double x) {
  constexpr double kLog2e = 1.44269504088896340736;
  constexpr double kLn2Hi = 6.93147180369123816490e-01;
  constexpr double kLn2Lo = 1.90821492927058770002e-10;
  constexpr double kShifter = 6755399441055744.0;  // 1.5 * 2^52: rounds to an integer
  x = x < -700.0 ? -700.0 : (x > 700.0 ? 700.0 : x);
  const double shifted = x * kLog2e + kShifter;
  const double k = shifted - kShifter;
  const std::int64_t ki =
      std::bit_cast<std::int64_t>(shifted) - std::bit_cast<std::int64_t>(kShifter);
  return {(x - k * kLn2Hi) - k * kLn2Lo, ki};
}

// (exp(r) - 1 - r) / r^2 on |r| <= ln2/2: Horner on the Taylor coefficients 1/14! .. 1/2,
// written out so ray loops stay free of inner loops (vectorises).
[[gnu::always_inline]] inline double exp_taylor_tail(double r) {
  double p = 1.0 / 87178291200.0;  // 1/14!
  p = p * r + 1.0 / 6227020800.0;
  p = p * r + 1.0 / 479001600.0;
  p = p * r + 1.0 / 39916800.0;
  p = p * r + 1.0 / 3628800.0;
  p = p * r + 1.0 / 362880.0;
  p = p * r + 1.0 / 40320.0;
  p = p * r + 1.0 / 5040.0;
  p = p * r + 1.0 / 720.0;
  p = p * r + 1.0 / 120.0;
  p = p * r + 1.0 / 24.0;
  p = p * r + 1.0 / 6.0;
  return p * r + 0.5;
}

// Branch-free exp for |x| <= 700 (clamped outside), ~1-2 ulp; vectorises.
// exp(x) = 2^k exp(r), exp(r) by its Taylor polynomial of degree 14.
[[gnu::always_inline]] inline double vexp(double x) {
  const ReducedExp reduced = reduce_exp(x);
  const double r = reduced.r;
  double p = exp_taylor_tail(r);
  p = p * r + 1.0;
  p = p * r + 1.0;
  return std::bit_cast<double>(std::bit_cast<std::int64_t>(p) + (reduced.k << 52));
}

// Branch-free square root for finite x > 0 (normal numbers), ~1 ulp; vectorises. (std::sqrt
// keeps a branch per call for errno under the project's flags, which stops vectorisation.)
// A bit-trick guess of 1/sqrt(x) (error < 3.5%), four Newton steps (error squares each time),
// then sqrt = x r with one Heron correction from the residual; 1/sqrt(x) is the Newton
// iterate itself (no division).
[[gnu::always_inline]] inline void vsqrt_and_inverse(double x, double& root, double& inverse) {
  const std::uint64_t bits = std::bit_cast<std::uint64_t>(x);
  double r = std::bit_cast<double>(0x5FE6EB50C7B537A9ull - (bits >> 1));
  const double half_x = 0.5 * x;
  r = r * (1.5 - half_x * r * r);
  r = r * (1.5 - half_x * r * r);
  r = r * (1.5 - half_x * r * r);
  r = r * (1.5 - half_x * r * r);
  const double s = x * r;
  root = s + 0.5 * r * (x - s * s);
  inverse = r;
}

[[gnu::always_inline]] inline double vsqrt(double x) {
  double root, inverse;
  vsqrt_and_inverse(x, root, inverse);
  return root;
}

// Principal square root of a + i b (never called at a = b = 0 here). Branch-free.
[[gnu::always_inline]] inline void complex_sqrt(double a, double b, double& re, double& im) {
  const double modulus = detail::vsqrt(a * a + b * b);
  double root, inverse_root;
  vsqrt_and_inverse(0.5 * (modulus + std::abs(a)), root, inverse_root);
  // Both candidates are finite, so an arithmetic blend replaces the branch (a select of values
  // from divisions is not if-converted under -ftrapping-math, which stops vectorisation).
  const double other = 0.5 * std::abs(b) * inverse_root;
  const double im_right = 0.5 * b * inverse_root;
  const double im_left = std::copysign(root, b);
  const double w = a >= 0.0 ? 1.0 : 0.0;
  re = w * root + (1.0 - w) * other;
  im = w * im_right + (1.0 - w) * im_left;
}

// For zeta = r2 * (base_r + i base_i): v = -zeta/(1+s)^2 and g = 2/(1+s), s = sqrt(1 - zeta).
[[gnu::always_inline]] inline void pfaff_argument(double r2, double base_r, double base_i, double& vr, double& vi,
                           double& gr, double& gi) {
  const double zr = r2 * base_r, zi = r2 * base_i;
  double sr, si;
  complex_sqrt(1.0 - zr, -zi, sr, si);
  const double dr = 1.0 + sr, di = si;
  const double inv = 1.0 / (dr * dr + di * di);
  const double ir = dr * inv, ii = -di * inv;  // 1/(1+s)
  gr = 2.0 * ir;
  gi = 2.0 * ii;
  const double i2r = ir * ir - ii * ii, i2i = 2.0 * ir * ii;
  vr = -(zr * i2r - zi * i2i);
  vi = -(zr * i2i + zi * i2r);
}

}  // namespace sublens::profiles::detail
