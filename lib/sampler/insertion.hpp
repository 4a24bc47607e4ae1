// The insertion-index test of a nested-sampling run (Fowlie, Handley & Su 2020, MNRAS 497,
// 5256, "Nested sampling cross-checks using order statistics"). When a new point joins the K−1
// surviving live points, the number of them it beats in ln L (its insertion index) is uniform
// on {0, ..., K−1} if the new point is an independent draw from the constrained prior,
// whatever the likelihood. Proposals that stay correlated with their start point, or that
// cannot reach part of the contour, bias the indices; a Kolmogorov-Smirnov test of their
// histogram against the discrete uniform tells it from the run alone, without a known answer.
// The asymptotic KS p-value is conservative for a discrete distribution (Fowlie et al. §3).
#pragma once

#include <cstdint>
#include <vector>

#include "io/json.hpp"

namespace sublens::sampler {

// Q_KS(λ) = 2 Σ_{j≥1} (−1)^{j−1} exp(−2 j² λ²), the Kolmogorov distribution's survival
// function (1 for λ → 0).
double kolmogorov_survival(double lambda);

class InsertionIndexTest {
 public:
  InsertionIndexTest() = default;
  explicit InsertionIndexTest(int live_points);

  // A new point with ln L `value` in slot `new_slot` of the live set: its index is the number
  // of the other K−1 live points below it, plus half of those tied with it (rounded down), so
  // a plateau does not read as bias.
  void add(double value, const std::vector<double>& live_log_likelihood, std::size_t new_slot);
  void add_index(int index) { ++counts_.at(static_cast<std::size_t>(index)); }

  int live_points() const { return static_cast<int>(counts_.size()); }
  std::int64_t total() const;
  const std::vector<std::int64_t>& counts() const { return counts_; }
  std::vector<std::int64_t>& counts() { return counts_; }

  // D = max_i |F_n(i) − (i + 1) / K| over the empirical CDF of the indices.
  double ks_statistic() const;
  // Q_KS((√n + 0.12 + 0.11/√n) D) (Stephens 1970); 1 when no index was recorded.
  double p_value() const;
  // Mean index / (K − 1): 0.5 when uniform; above it, new points sit too high in ln L (the
  // live set drifts up: correlated proposals), below it too low.
  double mean_fraction() const;
  // (mean_fraction − 1/2) over its standard error under uniform indices,
  // sqrt((K + 1) / (12 (K − 1) n)): a drift of the new points in ln L, to which the mean is
  // more sensitive than the KS statistic.
  double mean_z() const;

  // {"n", "ks_statistic", "p_value", "mean_fraction", "mean_z", "histogram"}.
  io::Json to_json() const;

 private:
  std::vector<std::int64_t> counts_;
};

}  // namespace sublens::sampler
