#include "sampler/prior.hpp"

#include <cmath>

#include "core/error.hpp"

namespace sublens::sampler {

using core::DataError;
using core::InputError;
using core::to_string_exact;

namespace {

constexpr double kSqrt2 = 1.4142135623730951;
constexpr double kLnSqrt2Pi = 0.91893853320467274;

std::string pair_text(double a, double b) {
  return "[" + to_string_exact(a) + ", " + to_string_exact(b) + "]";
}

// Survival function 1 - Phi(x), accurate in the upper tail.
double normal_sf(double x) { return 0.5 * std::erfc(x / kSqrt2); }

}  // namespace

double normal_cdf(double x) { return 0.5 * std::erfc(-x / kSqrt2); }

double normal_quantile(double p) {
  if (p <= 0.0) return -std::numeric_limits<double>::infinity();
  if (p >= 1.0) return std::numeric_limits<double>::infinity();
  // Acklam (2003) rational approximation, relative error 1.15e-9 ...
  static const double a[] = {-3.969683028665376e+01, 2.209460984245205e+02, -2.759285104469687e+02,
                             1.383577518672690e+02,  -3.066479806614716e+01, 2.506628277459239e+00};
  static const double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                             6.680131188771972e+01,  -1.328068155288572e+01};
  static const double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                             -2.549732539343734e+00, 4.374664141464968e+00,  2.938163982698783e+00};
  static const double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                             3.754408661907416e+00};
  const double p_low = 0.02425;
  double x;
  if (p < p_low) {
    const double q = std::sqrt(-2.0 * std::log(p));
    x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
  } else if (p <= 1.0 - p_low) {
    const double q = p - 0.5;
    const double r = q * q;
    x = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
        (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1.0);
  } else {
    const double q = std::sqrt(-2.0 * std::log1p(-p));
    x = -(((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
  }
  // ... refined by one Halley step on Phi(x) - p, which brings it to double precision.
  // In the upper half the residual is taken through the survival function to keep digits.
  const double residual = x <= 0.0 ? normal_cdf(x) - p : (1.0 - p) - normal_sf(x);
  const double step = residual * std::exp(0.5 * x * x + kLnSqrt2Pi);
  return x - step / (1.0 + 0.5 * x * step);
}

Prior Prior::uniform(double lower, double upper) {
  if (!(std::isfinite(lower) && std::isfinite(upper) && lower < upper)) {
    throw InputError(core::Location{}, "uniform prior limits are not an increasing finite pair",
                     pair_text(lower, upper), "a < b");
  }
  Prior prior;
  prior.kind = Kind::kUniform;
  prior.a = lower;
  prior.b = upper;
  return prior;
}

Prior Prior::log_uniform(double lower, double upper) {
  if (!(std::isfinite(lower) && std::isfinite(upper) && lower > 0.0 && lower < upper)) {
    throw InputError(core::Location{}, "log-uniform prior limits are not a positive increasing pair",
                     pair_text(lower, upper), "0 < a < b");
  }
  Prior prior;
  prior.kind = Kind::kLogUniform;
  prior.a = lower;
  prior.b = upper;
  return prior;
}

Prior Prior::gaussian(double mean, double width, double lower, double upper) {
  if (!(std::isfinite(mean) && std::isfinite(width) && width > 0.0)) {
    throw InputError(core::Location{}, "gaussian prior needs a finite mean and a positive width",
                     pair_text(mean, width), "[mu, sigma > 0]");
  }
  if (std::isnan(lower) || std::isnan(upper) || !(lower < upper)) {
    throw InputError(core::Location{}, "gaussian prior limits are not increasing",
                     pair_text(lower, upper), "a < b");
  }
  // The truncated mass must be representable, or from_unit would divide by zero.
  const double alpha = (lower - mean) / width, beta = (upper - mean) / width;
  const double mass = alpha > 0.0 ? normal_sf(alpha) - normal_sf(beta)
                                  : normal_cdf(beta) - normal_cdf(alpha);
  if (!(mass > 1e-300)) {
    throw InputError(core::Location{}, "gaussian prior has no mass inside its limits",
                     "mu " + to_string_exact(mean) + ", sigma " + to_string_exact(width) +
                         ", limits " + pair_text(lower, upper),
                     "limits within ~37 sigma of the mean");
  }
  Prior prior;
  prior.kind = Kind::kGaussian;
  prior.mu = mean;
  prior.sigma = width;
  prior.a = lower;
  prior.b = upper;
  return prior;
}

Prior Prior::fixed(double value) {
  if (!std::isfinite(value)) {
    throw InputError(core::Location{}, "fixed value is not finite", to_string_exact(value));
  }
  Prior prior;
  prior.kind = Kind::kFixed;
  prior.mu = value;
  prior.a = prior.b = value;
  return prior;
}

double Prior::from_unit(double u) const {
  switch (kind) {
    case Kind::kUniform:
      return a + u * (b - a);
    case Kind::kLogUniform:
      return std::exp(std::log(a) + u * std::log(b / a));
    case Kind::kGaussian: {
      const double alpha = (a - mu) / sigma, beta = (b - mu) / sigma;
      double x;
      if (alpha > 0.0) {
        // Both limits in the upper tail: invert the survival function, where the digits are.
        const double sf_a = normal_sf(alpha), sf_b = normal_sf(beta);
        x = -normal_quantile(sf_a - u * (sf_a - sf_b));
      } else {
        const double cdf_a = normal_cdf(alpha), cdf_b = normal_cdf(beta);
        x = normal_quantile(cdf_a + u * (cdf_b - cdf_a));
      }
      // Rounding must never leave the limits.
      return std::min(std::max(mu + sigma * x, a), b);
    }
    case Kind::kFixed:
      return mu;
  }
  return mu;
}

double Prior::to_unit(double v) const {
  double u = 0.0;
  switch (kind) {
    case Kind::kUniform:
      u = (v - a) / (b - a);
      break;
    case Kind::kLogUniform:
      u = v > 0.0 ? std::log(v / a) / std::log(b / a) : 0.0;
      break;
    case Kind::kGaussian: {
      // The CDF of the truncated normal, in the tail from_unit inverts.
      const double alpha = (a - mu) / sigma, beta = (b - mu) / sigma, x = (v - mu) / sigma;
      if (alpha > 0.0) {
        const double sf_a = normal_sf(alpha), sf_b = normal_sf(beta);
        u = (sf_a - normal_sf(x)) / (sf_a - sf_b);
      } else {
        const double cdf_a = normal_cdf(alpha), cdf_b = normal_cdf(beta);
        u = (normal_cdf(x) - cdf_a) / (cdf_b - cdf_a);
      }
      break;
    }
    case Kind::kFixed:
      return 0.0;
  }
  return std::isnan(u) ? 0.0 : std::min(std::max(u, 0.0), 1.0);
}

double Prior::log_density(double v) const {
  const double minus_inf = -std::numeric_limits<double>::infinity();
  switch (kind) {
    case Kind::kUniform:
      return (v < a || v > b) ? minus_inf : -std::log(b - a);
    case Kind::kLogUniform:
      return (v < a || v > b) ? minus_inf : -std::log(v) - std::log(std::log(b / a));
    case Kind::kGaussian: {
      if (v < a || v > b) return minus_inf;
      const double alpha = (a - mu) / sigma, beta = (b - mu) / sigma;
      const double mass = alpha > 0.0 ? normal_sf(alpha) - normal_sf(beta)
                                      : normal_cdf(beta) - normal_cdf(alpha);
      const double z = (v - mu) / sigma;
      return -0.5 * z * z - kLnSqrt2Pi - std::log(sigma) - std::log(mass);
    }
    case Kind::kFixed:
      return 0.0;
  }
  return 0.0;
}

io::Json Prior::to_json() const {
  io::Json out = io::Json::object();
  switch (kind) {
    case Kind::kUniform:
      out["uniform"] = {a, b};
      break;
    case Kind::kLogUniform:
      out["log_uniform"] = {a, b};
      break;
    case Kind::kGaussian:
      out["gaussian"] = {mu, sigma};
      if (std::isfinite(a) || std::isfinite(b)) {
        // JSON has no infinity: an open side is written as null.
        io::Json limits = io::Json::array();
        limits.push_back(std::isfinite(a) ? io::Json(a) : io::Json(nullptr));
        limits.push_back(std::isfinite(b) ? io::Json(b) : io::Json(nullptr));
        out["limits"] = limits;
      }
      break;
    case Kind::kFixed:
      out["fixed"] = mu;
      break;
  }
  return out;
}

namespace {

std::pair<double, double> read_pair(const io::JsonNode& node, const std::string& what) {
  if (!node.is_array() || node.size() != 2) {
    throw DataError(node.where(), what + " must be a two-number array",
                    node.is_array() ? std::to_string(node.size()) + " elements"
                                    : io::json_type_name(node.raw()),
                    "[" + what + "_1, " + what + "_2]");
  }
  return {node.at(std::size_t{0}).number(), node.at(std::size_t{1}).number()};
}

// Re-throws a constructor's InputError with the JSON location, as a DataError.
template <typename Make>
Prior located(const io::JsonNode& node, Make make) {
  try {
    return make();
  } catch (const InputError& error) {
    std::string message = error.what();
    if (message.rfind(": ", 0) == 0) message = message.substr(2);
    throw DataError(node.where().str() + ": " + message);
  }
}

}  // namespace

Prior parse_prior(const io::JsonNode& node) {
  if (node.is_number()) {
    const double value = node.number();
    return Prior::fixed(value);
  }
  if (!node.is_object()) {
    throw DataError(node.where(), "a parameter must be a number or a prior object",
                    io::json_type_name(node.raw()),
                    "v, {\"uniform\":[a,b]}, {\"log_uniform\":[a,b]}, "
                    "{\"gaussian\":[mu,sigma],\"limits\":[a,b]} or {\"fixed\":v}");
  }
  const std::vector<std::string> kinds = {"uniform", "log_uniform", "gaussian", "fixed"};
  int found = 0;
  std::string kind;
  for (const auto& name : kinds) {
    if (node.has(name)) {
      ++found;
      kind = name;
    }
  }
  if (found != 1) {
    throw DataError(node.where(), found == 0 ? "no prior kind given" : "more than one prior kind",
                    node.raw().dump(), "exactly one of uniform, log_uniform, gaussian, fixed");
  }
  if (kind == "gaussian") {
    node.reject_unknown_keys({"gaussian", "limits"});
    const auto [mean, width] = read_pair(node.at("gaussian"), "gaussian");
    double lower = -std::numeric_limits<double>::infinity();
    double upper = std::numeric_limits<double>::infinity();
    if (node.has("limits")) {
      const io::JsonNode limits = node.at("limits");
      if (!limits.is_array() || limits.size() != 2) {
        throw DataError(limits.where(), "limits must be a two-element array",
                        io::json_type_name(limits.raw()), "[a, b] (null for an open side)");
      }
      const io::JsonNode low = limits.at(std::size_t{0}), high = limits.at(std::size_t{1});
      if (!low.raw().is_null()) lower = low.number();
      if (!high.raw().is_null()) upper = high.number();
    }
    return located(node, [&] { return Prior::gaussian(mean, width, lower, upper); });
  }
  node.reject_unknown_keys({kind});
  if (kind == "fixed") {
    const double value = node.at("fixed").number();
    return Prior::fixed(value);
  }
  const auto [lower, upper] = read_pair(node.at(kind), kind);
  if (kind == "uniform") return located(node, [&] { return Prior::uniform(lower, upper); });
  return located(node, [&] { return Prior::log_uniform(lower, upper); });
}

}  // namespace sublens::sampler
