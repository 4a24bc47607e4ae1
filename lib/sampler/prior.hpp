// Priors of the nested sampler: the map from the unit cube to physical parameters.
//
// JSON forms (DESIGN.md §4), one per parameter:
//   {"uniform": [a, b]}                      a < b, both finite
//   {"log_uniform": [a, b]}                  0 < a < b; uniform in ln v
//   {"gaussian": [mu, sigma], "limits": [a, b]}   sigma > 0, a < b; the normal N(mu, sigma)
//                                            truncated to [a, b] ("limits" may be left out for
//                                            an untruncated normal)
//   {"fixed": v}  or a bare number v         not a sampled dimension
// from_unit(u) is the inverse CDF of the prior, u in [0, 1]; it is monotonic, so the unit
// cube's ordering is the parameter's.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "io/json.hpp"

namespace sublens::sampler {

struct Prior {
  enum class Kind { kUniform, kLogUniform, kGaussian, kFixed };
  Kind kind = Kind::kFixed;
  double a = 0.0;  // uniform / log-uniform: lower limit; gaussian: lower truncation
  double b = 0.0;  // uniform / log-uniform: upper limit; gaussian: upper truncation
  double mu = 0.0;     // gaussian mean; fixed: the value
  double sigma = 0.0;  // gaussian width

  static Prior uniform(double lower, double upper);
  static Prior log_uniform(double lower, double upper);
  static Prior gaussian(double mean, double width,
                        double lower = -std::numeric_limits<double>::infinity(),
                        double upper = std::numeric_limits<double>::infinity());
  static Prior fixed(double value);

  bool is_fixed() const { return kind == Kind::kFixed; }
  // Physical value at unit-cube coordinate u in [0, 1] (the inverse prior CDF).
  double from_unit(double u) const;
  // Unit-cube coordinate of a physical value: the prior CDF, from_unit's inverse, clamped to
  // [0, 1] outside the support (0 for fixed).
  double to_unit(double v) const;
  // ln of the prior density at v (-inf outside the support; 0 for fixed).
  double log_density(double v) const;
  // The same JSON form parse_prior reads.
  io::Json to_json() const;
};

// Parses one prior (see the header comment); DataError naming the key for a bad spec.
Prior parse_prior(const io::JsonNode& node);

// Standard normal CDF and its inverse (Acklam's rational start + one Halley step, ~1e-15).
double normal_cdf(double x);
double normal_quantile(double p);

}  // namespace sublens::sampler
