#include "sampler/insertion.hpp"

#include <algorithm>
#include <cmath>

namespace sublens::sampler {

double kolmogorov_survival(double lambda) {
  if (!(lambda > 0.0)) return 1.0;
  // The alternating series converges fast for λ ≳ 0.3; below it Q is 1 to double precision
  // (Q(0.3) = 0.99999...), where the series would need many terms.
  if (lambda < 0.2) return 1.0;
  double sum = 0.0, sign = 1.0;
  for (int j = 1; j <= 100; ++j) {
    const double term = std::exp(-2.0 * j * j * lambda * lambda);
    sum += sign * term;
    if (term < 1e-17 * std::max(sum, 1e-300)) break;
    sign = -sign;
  }
  return std::clamp(2.0 * sum, 0.0, 1.0);
}

InsertionIndexTest::InsertionIndexTest(int live_points)
    : counts_(static_cast<std::size_t>(std::max(1, live_points)), 0) {}

void InsertionIndexTest::add(double value, const std::vector<double>& live_log_likelihood,
                             std::size_t new_slot) {
  int below = 0, tied = 0;
  for (std::size_t k = 0; k < live_log_likelihood.size(); ++k) {
    if (k == new_slot) continue;
    if (live_log_likelihood[k] < value) {
      ++below;
    } else if (live_log_likelihood[k] == value) {
      ++tied;
    }
  }
  add_index(std::min(below + tied / 2, live_points() - 1));
}

std::int64_t InsertionIndexTest::total() const {
  std::int64_t n = 0;
  for (auto c : counts_) n += c;
  return n;
}

double InsertionIndexTest::ks_statistic() const {
  const std::int64_t n = total();
  if (n == 0) return 0.0;
  const double K = static_cast<double>(counts_.size());
  double cumulative = 0.0, d = 0.0;
  for (std::size_t i = 0; i < counts_.size(); ++i) {
    cumulative += static_cast<double>(counts_[i]);
    d = std::max(d, std::abs(cumulative / static_cast<double>(n) - static_cast<double>(i + 1) / K));
  }
  return d;
}

double InsertionIndexTest::p_value() const {
  const std::int64_t n = total();
  if (n == 0) return 1.0;
  const double root_n = std::sqrt(static_cast<double>(n));
  return kolmogorov_survival((root_n + 0.12 + 0.11 / root_n) * ks_statistic());
}

double InsertionIndexTest::mean_fraction() const {
  const std::int64_t n = total();
  if (n == 0 || counts_.size() < 2) return 0.5;
  double sum = 0.0;
  for (std::size_t i = 0; i < counts_.size(); ++i) sum += static_cast<double>(i) * static_cast<double>(counts_[i]);
  return sum / static_cast<double>(n) / static_cast<double>(counts_.size() - 1);
}

double InsertionIndexTest::mean_z() const {
  const std::int64_t n = total();
  if (n == 0 || counts_.size() < 2) return 0.0;
  const double K = static_cast<double>(counts_.size());
  return (mean_fraction() - 0.5) / std::sqrt((K + 1.0) / (12.0 * (K - 1.0) * static_cast<double>(n)));
}

io::Json InsertionIndexTest::to_json() const {
  return {{"n", total()}, {"ks_statistic", ks_statistic()}, {"p_value", p_value()},
          {"mean_fraction", mean_fraction()}, {"mean_z", mean_z()}, {"histogram", counts_}};
}

}  // namespace sublens::sampler
