// Prior passing between chained searches (paper §3.2; notes/pyautolens.md §7, PyAutoFit's
// prior passer with sigma = 3, use_errors, use_widths): a parameter that the previous search
// also fitted gets a Gaussian prior with mean = the previous median and
// sigma = max(3 x the previous posterior sigma, a per-parameter floor); the new prior's
// limits are those of the parameter's original prior. The previous posterior sigma is half
// the width of its 68% interval.
#pragma once

#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "io/json.hpp"

namespace sublens::pipeline {

struct PosteriorEstimate {
  double median = 0;
  double sigma = 0;  // half the 68% interval width
  double max_likelihood = 0;
};

// A floor on the passed sigma: absolute, or relative to |the previous median| (PyAutoFit's
// width_modifier types Absolute and Relative; e.g. its Einstein radius is relative 0.25).
struct PriorFloor {
  PriorFloor() = default;
  PriorFloor(double floor_value, bool is_relative = false) : value(floor_value), relative(is_relative) {}
  double value = 0;
  bool relative = false;
  double for_mean(double mean) const { return relative ? value * std::abs(mean) : value; }
};

struct PriorPassingSettings {
  double sigma_multiple = 3.0;
  // Floors by glob over parameter names, first match wins: a number is absolute ("*centre*"
  // 0.05), {"relative": r} relative to the previous median.
  std::vector<std::pair<std::string, PriorFloor>> floors;
  double default_floor = 0.0;
  // The floor for parameter `name` whose previous median is `mean`.
  double floor_for(const std::string& name, double mean) const;
  static PriorPassingSettings from_json(const io::JsonNode& node);
};

// A "sublens/prior-passing" version 1 file: {"sigma_multiple", "floors", "default_floor"}
// (grid-search --prior-passing), checked (InputError or DataError naming the file and key) and
// returned as written, for the grid to pass and record.
io::Json read_prior_passing_file(const std::string& path);

// The [lower, upper] limits an original prior implies (uniform, log_uniform, gaussian's
// "limits"); infinite where it has none.
std::pair<double, double> prior_limits(const io::Json& prior);

// The passed prior for one parameter.
io::Json passed_prior(const io::Json& original_prior, const PosteriorEstimate& previous,
                      double floor, double sigma_multiple);

// Reads a result's posterior estimates by parameter name ("posterior": {name: {...}}).
std::map<std::string, PosteriorEstimate> posterior_estimates(const io::JsonNode& result);

// Rewrites every prior object in a model JSON whose parameter name has an estimate.
// `fix` globs name parameters to fix at the previous maximum-likelihood value instead;
// `fresh` globs name parameters that keep their original prior.
io::Json pass_priors(const io::Json& model, const std::map<std::string, PosteriorEstimate>& previous,
                     const PriorPassingSettings& settings, const std::vector<std::string>& fix = {},
                     const std::vector<std::string>& fresh = {});

// The model with every Gaussian prior whose parameter `point` names (name -> value) moved to
// be centred on that value (clamped to the prior's limits), its sigma and limits kept: the
// refine's priors "from the grid result" (notes/pyautolens.md §7, subhalo stage [3]) when the
// grid's cells were maximised and have no posterior to pass.
io::Json recentred_priors(const io::Json& model, const io::Json& point);

}  // namespace sublens::pipeline
