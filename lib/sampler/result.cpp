// Posterior summaries and outputs of a finished nested-sampling run.
#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/error.hpp"
#include "io/atomic_output.hpp"
#include "io/fits.hpp"
#include "sampler/nested.hpp"

namespace sublens::sampler {

namespace {

// Weighted quantile: the CDF is linear between the weight midpoints of the sorted values.
double weighted_quantile(const std::vector<std::pair<double, double>>& sorted, double total,
                         double q) {
  double cumulative = 0.0;
  double previous_mid = 0.0, previous_value = sorted.front().first;
  for (std::size_t i = 0; i < sorted.size(); ++i) {
    const double mid = (cumulative + 0.5 * sorted[i].second) / total;
    if (mid >= q) {
      if (i == 0) return sorted[i].first;
      const double f = (q - previous_mid) / std::max(mid - previous_mid, 1e-300);
      return previous_value + f * (sorted[i].first - previous_value);
    }
    cumulative += sorted[i].second;
    previous_mid = mid;
    previous_value = sorted[i].first;
  }
  return sorted.back().first;
}

void check_names(const std::vector<std::string>& names, std::size_t count) {
  if (names.size() != count) {
    throw core::InternalError("sampler::Result: " + std::to_string(names.size()) +
                              " parameter names for " + std::to_string(count) + " parameters");
  }
}

// The posterior the summaries describe, point by point (theta, ln L, weight): the ensemble's
// kept positions with equal weights when the run was refined (Settings::ensemble), else the
// nested samples with their posterior weights.
template <class Visit>
void for_each_posterior_point(const Result& r, Visit visit) {
  if (!r.ensemble_samples.empty()) {
    for (std::size_t i = 0; i < r.ensemble_samples.size(); ++i)
      visit(r.ensemble_samples[i], r.ensemble_log_likelihood[i], 1.0);
    return;
  }
  for (std::size_t i = 0; i < r.samples.size() && i < r.log_weight.size(); ++i)
    visit(r.samples[i], r.log_likelihood[i], std::exp(r.log_weight[i]));
}

// Equal-weight posterior draws (theta, ln L): the ensemble's kept positions when the run was
// refined, else the nested samples' systematic resampling.
template <class Visit>
void for_each_equal_weight_point(const Result& r, Visit visit) {
  if (!r.ensemble_samples.empty()) {
    for (std::size_t i = 0; i < r.ensemble_samples.size(); ++i) visit(r.ensemble_samples[i], r.ensemble_log_likelihood[i]);
    return;
  }
  for (std::size_t i : r.equal_weight) visit(r.samples[i], r.log_likelihood[i]);
}

}  // namespace

double Result::posterior_mean_log_likelihood() const {
  double mean = 0.0, total = 0.0;
  for_each_posterior_point(*this, [&](const std::vector<double>&, double log_l, double w) {
    mean += w * log_l;
    total += w;
  });
  return total > 0 ? mean / total : 0.0;
}

std::vector<ParameterSummary> Result::summarise(const std::vector<std::string>& names) const {
  check_names(names, priors.size());
  std::vector<ParameterSummary> out;
  for (std::size_t p = 0; p < priors.size(); ++p) {
    ParameterSummary s;
    s.name = names[p];
    s.fixed = priors[p].is_fixed();
    std::vector<std::pair<double, double>> values;
    double total = 0.0, mean = 0.0;
    for_each_posterior_point(*this, [&](const std::vector<double>& theta, double, double w) {
      values.emplace_back(theta[p], w);
      total += w;
      mean += w * theta[p];
    });
    mean /= total;
    double variance = 0.0;
    for (const auto& [v, w] : values) variance += w * (v - mean) * (v - mean);
    s.mean = mean;
    s.sd = std::sqrt(variance / total);
    std::sort(values.begin(), values.end());
    s.median = weighted_quantile(values, total, 0.5);
    s.lower_68 = weighted_quantile(values, total, 0.5 - 0.682689492137086 / 2);
    s.upper_68 = weighted_quantile(values, total, 0.5 + 0.682689492137086 / 2);
    s.lower_99 = weighted_quantile(values, total, 0.005);
    s.upper_99 = weighted_quantile(values, total, 0.995);
    out.push_back(s);
  }
  return out;
}

io::Json Result::ensemble_json() const {
  return {{"walkers", ensemble_walkers}, {"steps", ensemble_steps}, {"kept", ensemble_samples.size()},
          {"calls", ensemble_calls}, {"acceptance", ensemble_acceptance}};
}

io::Json Result::summary_json(const std::vector<std::string>& names) const {
  const std::vector<ParameterSummary> summary = summarise(names);
  io::Json out = io::Json::object();
  out["log_z"] = log_z;
  out["log_z_err"] = log_z_err;
  out["log_z_err_information"] = log_z_err_information;
  out["information"] = information;
  out["max_log_likelihood"] = max_log_likelihood;
  io::Json best = io::Json::object();
  for (std::size_t p = 0; p < names.size(); ++p) best[names[p]] = max_likelihood[p];
  out["max_likelihood"] = best;
  io::Json posterior = io::Json::object();
  for (std::size_t p = 0; p < summary.size(); ++p) {
    const auto& s = summary[p];
    io::Json entry = io::Json::object();
    entry["prior"] = priors[p].to_json();
    entry["median"] = s.median;
    entry["interval_68"] = {s.lower_68, s.upper_68};
    entry["interval_99"] = {s.lower_99, s.upper_99};
    entry["mean"] = s.mean;
    entry["sd"] = s.sd;
    posterior[s.name] = entry;
  }
  out["posterior"] = posterior;
  out["calls"] = calls;
  out["iterations"] = iterations;
  out["wall_s"] = wall_seconds;
  out["termination"] = termination;
  out["samples"] = samples.size();
  out["effective_sample_size"] = effective_sample_size;
  out["failed_chains"] = failed_chains;
  out["uniform_points"] = uniform_points;
  out["stale_proposals"] = stale_proposals;
  io::Json insertion_json = insertion.to_json();
  if (insertion_partial) insertion_json["partial"] = true;
  out["insertion_index"] = insertion_json;
  // Only a refined run reports its ensemble, so other results keep their keys.
  if (ensemble_steps > 0) out["ensemble"] = ensemble_json();
  // Only a clustered run reports its clusters, so unclustered results keep their keys.
  if (max_clusters > 1 || clusters > 1) {
    out["clusters"] = clusters;
    out["max_clusters"] = max_clusters;
  }
  io::Json sampler = io::Json::object();
  sampler["live_points"] = live_points;
  sampler["dlogz"] = dlogz;
  sampler["method"] = method;
  sampler["slices"] = slices;
  sampler["threads"] = threads;
  sampler["seed"] = seed;
  out["sampler"] = sampler;
  return out;
}

void Result::write_samples_fits(const std::string& path, const io::Provenance& provenance,
                                const std::vector<std::string>& names) const {
  check_names(names, priors.size());
  io::Table weighted;
  io::TableColumn weight{"WEIGHT", "", {}}, log_w{"LOG_WEIGHT", "", log_weight},
      log_l{"LOG_L", "", log_likelihood}, log_x{"LOG_X", "", log_volume};
  for (double lw : log_weight) weight.values.push_back(std::exp(lw));
  weighted.columns = {weight, log_w, log_l, log_x};
  io::Table equal;
  io::TableColumn equal_log_l{"LOG_L", "", {}};
  std::vector<io::TableColumn> equal_columns;
  for (const auto& name : names) equal_columns.push_back({name, "", {}});
  for_each_equal_weight_point(*this, [&](const std::vector<double>& theta, double log_l) {
    equal_log_l.values.push_back(log_l);
    for (std::size_t p = 0; p < names.size(); ++p) equal_columns[p].values.push_back(theta[p]);
  });
  equal.columns = {equal_log_l};
  for (std::size_t p = 0; p < names.size(); ++p) {
    io::TableColumn column{names[p], "", {}};
    for (const auto& sample : samples) column.values.push_back(sample[p]);
    weighted.columns.push_back(std::move(column));
    equal.columns.push_back(std::move(equal_columns[p]));
  }
  const std::vector<io::FitsKeyword> keywords = {
      {"LOGZ", log_z, "ln evidence"},
      {"LOGZERR", log_z_err, "ln Z error (strand bootstrap + volume jitter)"},
      {"NLIVE", static_cast<long long>(live_points), "live points"},
      {"NCALL", static_cast<long long>(calls), "likelihood calls"},
      {"MAXLOGL", max_log_likelihood, "maximum ln L"}};
  io::AtomicOutput output(path);
  {
    io::FitsWriter writer(output.temp_path(), provenance, output.target());
    writer.add_table("SAMPLES", weighted, keywords);
    writer.add_table("EQUAL_WEIGHT", equal, keywords);
    writer.close();
  }
  output.commit();
}

}  // namespace sublens::sampler
