#include "pipeline/prior_passing.hpp"

#include "core/glob.hpp"

#include <cmath>
#include <functional>
#include <limits>

#include "core/error.hpp"

namespace sublens::pipeline {

namespace {
using core::glob_match_any;
constexpr double kInf = std::numeric_limits<double>::infinity();
}  // namespace

double PriorPassingSettings::floor_for(const std::string& name, double mean) const {
  for (const auto& [pattern, floor] : floors) {
    if (core::glob_match(pattern, name)) return floor.for_mean(mean);
  }
  return default_floor;
}

PriorPassingSettings PriorPassingSettings::from_json(const io::JsonNode& node) {
  PriorPassingSettings settings;
  node.reject_unknown_keys({"schema", "version", "description", "sigma_multiple", "floors", "default_floor"});
  settings.sigma_multiple = node.number_or("sigma_multiple", settings.sigma_multiple);
  settings.default_floor = node.number_or("default_floor", settings.default_floor);
  if (!(settings.sigma_multiple > 0)) {
    throw core::DataError(node.at("sigma_multiple").where(), "must be positive",
                          core::to_string_exact(settings.sigma_multiple), "> 0");
  }
  if (node.has("floors")) {
    const io::JsonNode floors = node.at("floors");
    for (const auto& key : floors.keys()) {
      const io::JsonNode entry = floors.at(key);
      PriorFloor floor;
      if (entry.is_object()) {
        entry.reject_unknown_keys({"relative"});
        floor.value = entry.at("relative").number();
        floor.relative = true;
      } else {
        floor.value = entry.number();
      }
      if (!(floor.value >= 0) || !std::isfinite(floor.value)) {
        throw core::DataError(entry.where(), "a floor must be finite and non-negative",
                              core::to_string_exact(floor.value), ">= 0 (absolute) or {\"relative\": r >= 0}");
      }
      settings.floors.emplace_back(key, floor);
    }
  }
  return settings;
}

io::Json read_prior_passing_file(const std::string& path) {
  const auto document = io::read_json(path);
  io::require_schema(document, "sublens/prior-passing", 1);
  PriorPassingSettings::from_json(io::JsonNode(document));
  return document.root;
}

std::pair<double, double> prior_limits(const io::Json& prior) {
  if (prior.contains("limits")) return {prior["limits"][0].get<double>(), prior["limits"][1].get<double>()};
  if (prior.contains("uniform")) return {prior["uniform"][0].get<double>(), prior["uniform"][1].get<double>()};
  if (prior.contains("log_uniform")) {
    return {prior["log_uniform"][0].get<double>(), prior["log_uniform"][1].get<double>()};
  }
  return {-kInf, kInf};
}

io::Json passed_prior(const io::Json& original_prior, const PosteriorEstimate& previous, double floor,
                      double sigma_multiple) {
  const auto [lower, upper] = prior_limits(original_prior);
  const double sigma = std::max(sigma_multiple * previous.sigma, floor);
  io::Json prior = io::Json::object();
  // Keep the mean inside the limits, or the truncated Gaussian would be degenerate.
  const double mean = std::min(std::max(previous.median, lower), upper);
  prior["gaussian"] = {mean, sigma > 0 ? sigma : std::abs(mean) * 1e-3 + 1e-6};
  if (std::isfinite(lower) || std::isfinite(upper)) prior["limits"] = {lower, upper};
  return prior;
}

std::map<std::string, PosteriorEstimate> posterior_estimates(const io::JsonNode& result) {
  std::map<std::string, PosteriorEstimate> estimates;
  const io::JsonNode posterior = result.at("posterior");
  for (const auto& name : posterior.keys()) {
    const io::JsonNode entry = posterior.at(name);
    PosteriorEstimate estimate;
    estimate.median = entry.at("median").number();
    if (entry.has("interval_68") || !entry.has("sd_carried")) {
      const auto interval = entry.at("interval_68").numbers();
      estimate.sigma = 0.5 * (interval.at(1) - interval.at(0));
    } else {
      // An optimised search's entry: the width it carried from the search before it.
      estimate.sigma = entry.at("sd_carried").number();
    }
    estimate.max_likelihood = entry.number_or("max_likelihood", estimate.median);
    estimates[name] = estimate;
  }
  return estimates;
}

namespace {

// Walks one profile list, calling rewrite_value(value, name) on every parameter value in place;
// names as model::ModelParameterisation.
void rewrite_group(io::Json& group, const std::string& group_name,
                   const std::function<void(io::Json&, const std::string&)>& rewrite_value) {
  auto rewrite_profile = [&](io::Json& profile, const std::string& prefix) {
    for (auto it = profile.begin(); it != profile.end(); ++it) {
      const std::string key = it.key();
      if (key == "type" || key == "name") continue;
      if (key == "centre" && it.value().is_array() && it.value().size() == 2) {
        rewrite_value(it.value()[0], prefix + ".centre_x");
        rewrite_value(it.value()[1], prefix + ".centre_y");
      } else if (key == "gaussians" && it.value().is_array()) {
        for (std::size_t i = 0; i < it.value().size(); ++i) {
          for (auto c = it.value()[i].begin(); c != it.value()[i].end(); ++c) {
            rewrite_value(c.value(), prefix + ".gaussians[" + std::to_string(i) + "]." + c.key());
          }
        }
      } else if (key == "regularisation" && it.value().is_object()) {
        // A pixelised source's coefficients (model/pixelised_likelihood.hpp names them
        // source.regularisation.<key>).
        for (auto c = it.value().begin(); c != it.value().end(); ++c) {
          if (c.key() != "type") rewrite_value(c.value(), "source.regularisation." + c.key());
        }
      } else {
        rewrite_value(it.value(), prefix + "." + key);
      }
    }
  };
  if (group.is_array()) {
    for (std::size_t i = 0; i < group.size(); ++i) {
      const std::string prefix = group[i].contains("name") ? group[i]["name"].get<std::string>()
                                                           : group_name + "[" + std::to_string(i) + "]";
      rewrite_profile(group[i], prefix);
    }
  } else if (group.is_object()) {
    const std::string prefix = group.contains("name") ? group["name"].get<std::string>() : group_name + "[0]";
    rewrite_profile(group, prefix);
  }
}

}  // namespace

io::Json pass_priors(const io::Json& model, const std::map<std::string, PosteriorEstimate>& previous,
                     const PriorPassingSettings& settings, const std::vector<std::string>& fix,
                     const std::vector<std::string>& fresh) {
  io::Json out = model;
  // The parameters fixed so far in this rewrite, by name. A value tied to one of them
  // ({"same_as": name}: the decomposed model's stellar components share one Psi) is fixed to
  // the same value, since a tie needs a free parameter to follow.
  std::map<std::string, double> fixed_now;
  auto rewrite_value = [&](io::Json& value, const std::string& name) {
    if (value.is_object() && value.contains("same_as") && value["same_as"].is_string()) {
      auto tied = fixed_now.find(value["same_as"].get<std::string>());
      if (tied != fixed_now.end()) value = io::Json{{"fixed", tied->second}};
      return;
    }
    if (!value.is_object() || value.contains("fixed")) return;
    auto found = previous.find(name);
    if (found == previous.end() || glob_match_any(fresh, name)) return;
    if (glob_match_any(fix, name)) {
      value = io::Json{{"fixed", found->second.max_likelihood}};
      fixed_now[name] = found->second.max_likelihood;
      return;
    }
    value = passed_prior(value, found->second, settings.floor_for(name, found->second.median), settings.sigma_multiple);
  };
  if (out.contains("mass")) rewrite_group(out["mass"], "mass", rewrite_value);
  if (out.contains("source")) rewrite_group(out["source"], "source", rewrite_value);
  return out;
}

io::Json recentred_priors(const io::Json& model, const io::Json& point) {
  io::Json out = model;
  auto recentre = [&](io::Json& value, const std::string& name) {
    if (!value.is_object() || !value.contains("gaussian") || !point.contains(name)) return;
    const auto [lower, upper] = prior_limits(value);
    value["gaussian"][0] = std::min(std::max(point[name].get<double>(), lower), upper);
  };
  if (out.contains("mass")) rewrite_group(out["mass"], "mass", recentre);
  if (out.contains("source")) rewrite_group(out["source"], "source", recentre);
  return out;
}

}  // namespace sublens::pipeline
