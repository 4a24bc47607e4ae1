#include "pipeline/subhalo_search.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <limits>
#include <optional>

#include "core/error.hpp"
#include "imaging/simulation.hpp"
#include "io/atomic_output.hpp"
#include "io/fits.hpp"
#include "lensing/lens_model.hpp"
#include "model/positions.hpp"

namespace sublens::pipeline {

namespace fs = std::filesystem;
using core::DataError;

io::Json macro_model(const io::JsonNode& smooth, const PriorPassingSettings& passing) {
  return pass_priors(smooth.at("model").raw(), posterior_estimates(smooth), passing);
}

model::LikelihoodSettings smooth_likelihood(const io::JsonNode& smooth, const io::Json& overrides) {
  io::Json merged = smooth.has("likelihood") ? smooth.at("likelihood").raw() : io::Json::object();
  if (overrides.is_object()) {
    for (auto it = overrides.begin(); it != overrides.end(); ++it) merged[it.key()] = it.value();
  }
  return model::LikelihoodSettings::from_json(io::JsonNode(merged, smooth.file(), "likelihood"));
}

namespace {

PriorPassingSettings passing_of(const io::JsonNode& smooth) {
  return smooth.has("prior_passing") ? PriorPassingSettings::from_json(smooth.at("prior_passing"))
                                     : PriorPassingSettings{};
}

void check_smooth(const io::JsonNode& smooth, const DatasetRef& dataset) {
  if (smooth.string_or("schema", "") != kResultSchema) {
    throw DataError(core::Location{smooth.file(), "schema"}, "not a fit-smooth result",
                    "\"" + smooth.string_or("schema", "") + "\"", std::string("\"") + kResultSchema + "\"");
  }
  require_same_dataset(smooth, dataset);
}

double image_half_size(const DatasetRef& dataset) {
  return 0.5 * std::min(dataset.dataset->nx(), dataset.dataset->ny()) * dataset.dataset->pixel_scale;
}

// The base model of a second-subhalo search: the refine search's model (macro model + the
// first subhalo) with every prior passed from the refine posterior.
io::Json model_with_first_subhalo(const io::JsonNode& refine, const PriorPassingSettings& passing,
                                  const DatasetRef& dataset) {
  const std::string schema = refine.string_or("schema", "");
  if (schema != kRefineSchema) {
    throw DataError(core::Location{refine.file(), "schema"}, "not a refine result", "\"" + schema + "\"",
                    std::string("\"") + kRefineSchema + "\"");
  }
  if (refine.has("skipped") && refine.at("skipped").boolean()) {
    throw DataError(core::Location{refine.file(), "skipped"}, "the refine was skipped, so there is no first subhalo",
                    refine.string_or("reason", ""), "a refine.json with a refined subhalo");
  }
  require_same_dataset(refine, dataset);
  if (!refine.has("search") || !refine.at("search").has("model") || !refine.at("search").has("posterior")) {
    throw DataError(core::Location{refine.file(), "search"}, "the refine result lacks its search's model and posterior",
                    {}, "a refine.json written by this version of refine");
  }
  const io::JsonNode search = refine.at("search");
  return pass_priors(search.at("model").raw(), posterior_estimates(search), passing);
}

// Where optimised cells start: the result's maximum-likelihood point (none: an optimised search
// then names the parameter its start lacks).
io::Json start_of(const io::Json& result) {
  return result.contains("max_likelihood") ? max_likelihood_by_name(result) : io::Json::object();
}

}  // namespace

GridBase grid_base(const io::JsonNode& smooth, const io::JsonNode* first_subhalo,
                   const SubhaloSearchSettings& settings, const DatasetRef& dataset) {
  check_smooth(smooth, dataset);
  settings.grid.validate(image_half_size(dataset), core::Location{"", "grid (--cells-per-side, --half-extent)"});
  GridBase base;
  const bool own_passing = !settings.prior_passing.is_null();
  const PriorPassingSettings passing =
      own_passing ? PriorPassingSettings::from_json(io::JsonNode(settings.prior_passing, "--prior-passing"))
                  : passing_of(smooth);
  base.smooth_file = smooth.file();
  base.prior_passing = own_passing ? settings.prior_passing
                       : smooth.has("prior_passing") ? smooth.at("prior_passing").raw()
                                                     : io::Json::object();
  base.likelihood = smooth_likelihood(smooth, settings.likelihood);
  require_fit_mask(dataset, base.likelihood, core::Location{smooth.file(), "likelihood.mask_radius"});
  if (first_subhalo) {
    base.model = model_with_first_subhalo(*first_subhalo, passing, dataset);
    base.start = start_of(first_subhalo->at("search").raw());
    base.start_posterior = first_subhalo->at("search").at("posterior").raw();
    base.first_subhalo = {{"refine", first_subhalo->file()},
                          {"subhalo_name", first_subhalo->string_or("subhalo_name", "subhalo")},
                          {"posterior", first_subhalo->at("posterior").raw()}};
  } else {
    base.model = macro_model(smooth, passing);
    base.start = start_of(smooth.raw());
    base.start_posterior = smooth.has("posterior") ? smooth.at("posterior").raw() : io::Json::object();
  }
  if (!settings.source_overrides.is_object())
    throw DataError(core::Location{smooth.file(), "source overrides"}, "the source overrides must be an object of source keys");
  // Source overrides and a surrogate likelihood change a pixelised source's mesh interpolation.
  const auto require_pixelised_source = [&](const std::string& what) {
    const std::string type = source_type_of(base.model);
    if (type != "pixelised")
      throw DataError(core::Location{smooth.file(), "model.source.type"}, what + " need a pixelised source",
                      type.empty() ? std::string("no source") : "\"" + type + "\"", "\"pixelised\"");
  };
  if (!settings.source_overrides.empty()) {
    require_pixelised_source("source overrides (--source-interpolation)");
    base.model = with_source_keys(base.model, settings.source_overrides);
  }
  if (!settings.surrogate_source.empty()) require_pixelised_source("a surrogate likelihood (--surrogate-interpolation) would");
  base.subhalo_name = next_subhalo_name(base.model);
  base.adapt = adapt_image_of_result(smooth);
  return base;
}

namespace {

SearchSampling search_sampling(const SubhaloSearchSettings& settings, int live_points) {
  SearchSampling sampling{live_points, settings.dlogz, 0, settings.slices, settings.method, settings.polish_calls, settings.slices_per_dimension};
  sampling.polish_method = settings.polish_method;
  sampling.ensemble_steps = settings.ensemble_steps;
  return sampling;
}

// The optimised searches' starting points (SubhaloSearchSettings::cell_search "optimise").
SearchSampling optimise_sampling(const SubhaloSearchSettings& settings, const GridBase& base, int live_points,
                                 const CellBounds* cell) {
  SearchSampling sampling = search_sampling(settings, live_points);
  sampling.search = "optimise";
  sampling.start_posterior = base.start_posterior;
  sampling.surrogate_source = settings.surrogate_source;
  sampling.surrogate_polish_calls = settings.surrogate_polish_calls;
  sampling.starts = io::Json::array();
  if (settings.optimise_macro_step > 0) {
    for (const auto& [key, value] : base.start.items()) sampling.start_steps[key] = settings.optimise_macro_step;
  }
  if (!cell) {
    sampling.starts.push_back(base.start);
    return sampling;
  }
  const std::string& name = base.subhalo_name;
  for (double log10_m200 : settings.optimise_log10_masses) {
    io::Json start = base.start;
    start[name + ".centre_x"] = 0.5 * (cell->x_min + cell->x_max);
    start[name + ".centre_y"] = 0.5 * (cell->y_min + cell->y_max);
    start[name + ".m200"] = std::pow(10.0, log10_m200);
    sampling.starts.push_back(start);
  }
  // A quarter of the cell in position, 0.5 dex in mass (the prior's 5 dex are the unit).
  sampling.start_steps[name + ".centre_x"] = 0.25;
  sampling.start_steps[name + ".centre_y"] = 0.25;
  sampling.start_steps[name + ".m200"] = 0.1;
  sampling.screen_draws = settings.optimise_screen_draws;
  sampling.polish_starts = settings.optimise_polish_starts;
  sampling.screen_parameters = {name + ".centre_x", name + ".centre_y", name + ".m200"};
  return sampling;
}

}  // namespace

io::Json run_baseline(const GridBase& base, const SubhaloSearchSettings& settings, const DatasetRef& dataset,
                      const RunOptions& options, const std::string& directory, const io::Provenance& provenance) {
  const SearchSampling sampling = settings.cell_search == "optimise"
                                      ? optimise_sampling(settings, base, settings.baseline_live_points, nullptr)
                                      : search_sampling(settings, settings.baseline_live_points);
  return run_search("baseline", base.model, sampling, base.likelihood, dataset, options, directory, provenance,
                    base.adapt ? &*base.adapt : nullptr);
}

io::Json run_cell(const GridBase& base, int cell, const SubhaloSearchSettings& settings, const DatasetRef& dataset,
                  const RunOptions& options, const std::string& directory, const io::Provenance& provenance) {
  const CellBounds bounds = cell_bounds(settings.grid, cell);
  const io::Json model = with_extra_mass(base.model, subhalo_profile_for_cell(settings.grid, bounds, base.subhalo_name));
  const SearchSampling sampling = settings.cell_search == "optimise"
                                      ? optimise_sampling(settings, base, settings.cell_live_points, &bounds)
                                      : search_sampling(settings, settings.cell_live_points);
  // The folder exists before the sampler's first checkpoint is written into it.
  const std::string cells = (fs::path(directory) / "cells").string();
  fs::create_directories(cells);
  return run_search(std::to_string(cell), model, sampling, base.likelihood, dataset, options, cells, provenance,
                    base.adapt ? &*base.adapt : nullptr);
}

io::Json log10_mass_summary(const io::Json& m200) {
  auto lg = [](double v) { return std::log10(v); };
  io::Json out = io::Json::object();
  out["median"] = lg(m200["median"].get<double>());
  out["interval_68"] = {lg(m200["interval_68"][0].get<double>()), lg(m200["interval_68"][1].get<double>())};
  out["interval_99"] = {lg(m200["interval_99"][0].get<double>()), lg(m200["interval_99"][1].get<double>())};
  if (m200.contains("max_likelihood")) out["max_likelihood"] = lg(m200["max_likelihood"].get<double>());
  return out;
}

namespace {
// A part of a grid (a baseline, cell or grid.json) of the given schema, for this dataset;
// InputError naming the file and what to run when it is missing.
io::Json read_grid_part(const fs::path& path, const char* schema, int version, const DatasetRef& dataset,
                        const std::string& expected) {
  if (!fs::exists(path)) {
    throw core::InputError(core::Location{path.string(), {}}, "a grid search result is missing", {}, expected);
  }
  const auto document = io::read_json(path.string());
  io::require_schema(document, schema, version);
  require_same_dataset(io::JsonNode(document), dataset);
  return document.root;
}

// The posterior of the search's subhalo `name`, under the generic keys "subhalo.*".
io::Json subhalo_summary(const io::Json& result, const std::string& name) {
  const io::Json& posterior = result["posterior"];
  io::Json out = io::Json::object();
  // An optimised search's "posterior" holds only the maximum-likelihood point.
  if (!posterior.contains(name + ".m200") || !posterior[name + ".m200"].contains("median")) return out;
  for (const char* key : {"centre_x", "centre_y"}) {
    if (posterior.contains(name + "." + key)) out[std::string("subhalo.") + key] = posterior[name + "." + key];
  }
  if (posterior.contains(name + ".m200")) out["subhalo.log10_m200"] = log10_mass_summary(posterior[name + ".m200"]);
  return out;
}

// A cell collected into a grid must be that grid's cell: its subhalo's centre box is the one
// this grid (cells per side, half-extent) gives cell k, and it was fitted to this smooth result
// (its provenance's smooth.json, when it names one, has the current file's sha256). Otherwise
// the grid would put one grid's maxima under another's bounds without a word.
void require_cell_of_this_grid(const io::Json& cell, const std::string& cell_path, const GridSpec& grid, int k,
                               const std::string& subhalo_name, const std::string& smooth_file,
                               const std::string& smooth_sha256, const io::Json* expected_model = nullptr) {
  const CellBounds b = cell_bounds(grid, k);
  for (const auto& component : cell["model"]["mass"]) {
    if (component.value("name", std::string()) != subhalo_name || !component.contains("centre")) continue;
    const io::Json& centre = component["centre"];
    if (!centre.is_array() || centre.size() != 2 || !centre[0].contains("uniform") || !centre[1].contains("uniform"))
      continue;
    const double got[4] = {centre[0]["uniform"][0].get<double>(), centre[0]["uniform"][1].get<double>(),
                           centre[1]["uniform"][0].get<double>(), centre[1]["uniform"][1].get<double>()};
    const double want[4] = {b.x_min, b.x_max, b.y_min, b.y_max};
    for (int i = 0; i < 4; ++i) {
      if (std::abs(got[i] - want[i]) > 1e-9 * std::max(1.0, std::abs(want[i]))) {
        throw DataError(core::Location{cell_path, "model.mass[" + subhalo_name + "].centre"},
                        "the cell's box is not this grid's cell " + std::to_string(k),
                        "x [" + core::to_string_exact(got[0]) + ", " + core::to_string_exact(got[1]) + "], y [" +
                            core::to_string_exact(got[2]) + ", " + core::to_string_exact(got[3]) + "]",
                        "x [" + core::to_string_exact(want[0]) + ", " + core::to_string_exact(want[1]) + "], y [" +
                            core::to_string_exact(want[2]) + ", " + core::to_string_exact(want[3]) +
                            "] (the same --cells-per-side and --half-extent as the cells were run with)");
      }
    }
  }
  if (expected_model && cell["model"] != *expected_model) {
    throw DataError(core::Location{cell_path, "model"}, "the cell's model is not this grid's",
                    "other priors (another smooth result, --prior-passing or grid option)",
                    "the macro model and cell box this grid gives cell " + std::to_string(k) +
                        " (run the cells again with this grid's settings)");
  }
  if (smooth_sha256.empty() || !cell.contains("provenance") || !cell["provenance"].contains("inputs")) return;
  for (const auto& input : cell["provenance"]["inputs"]) {
    const std::string path = input.value("path", std::string());
    if (fs::path(path).filename() != fs::path(smooth_file).filename()) continue;
    if (input.value("sha256", std::string()) != smooth_sha256) {
      throw DataError(core::Location{cell_path, "provenance.inputs"}, "the cell was fitted to another smooth result",
                      path + " with sha256 " + input.value("sha256", std::string()),
                      smooth_file + "'s " + smooth_sha256 + " (run the cells again from this smooth result)");
    }
  }
}
}  // namespace

io::Json collect_grid(const GridBase& base, const SubhaloSearchSettings& settings, const DatasetRef& dataset,
                      const std::string& directory, const io::Provenance& provenance) {
  const GridSpec& grid = settings.grid;
  const std::string& name = base.subhalo_name;
  const auto read_result = [&](const fs::path& path) {
    return read_grid_part(path, kResultSchema, kResultVersion, dataset,
                          "run the baseline and every cell first (--baseline, --cell K)");
  };
  const std::string baseline_path = (fs::path(directory) / "baseline.json").string();
  const io::Json baseline = read_result(baseline_path);
  if (baseline["model"] != base.model) {
    throw DataError(core::Location{baseline_path, "model"}, "the baseline's model is not this grid's macro model",
                    "other priors (another smooth result, --prior-passing or grid option)",
                    "the macro model this grid passes from its smooth result (run --baseline again)");
  }
  const double search_base_logl = baseline["max_log_likelihood"].get<double>();
  // Optimised searches (cell_search "optimise") have no evidence: Delta ln Z is then null.
  const auto evidence_of = [](const io::Json& result) {
    return result["log_evidence"].is_number() ? result["log_evidence"].get<double>() : std::nan("");
  };
  const double base_logz = evidence_of(baseline);
  // The parts collected are inputs too: a grid names the very baseline and cells it was made
  // from, so a replay (scripts/verify-results.sh) or a reader can check them.
  io::Provenance recorded = provenance;
  recorded.add_input(baseline_path, io::sha256_of_file(baseline_path));
  std::vector<io::Json> cell_results;
  const std::string smooth_sha256 = fs::exists(base.smooth_file) ? io::sha256_of_file(base.smooth_file) : std::string();
  for (int k = 0; k < grid.cell_count(); ++k) {
    const std::string cell_path = (fs::path(directory) / "cells" / (std::to_string(k) + ".json")).string();
    cell_results.push_back(read_result(cell_path));
    const io::Json expected_model = with_extra_mass(base.model, subhalo_profile_for_cell(grid, cell_bounds(grid, k), name));
    require_cell_of_this_grid(cell_results.back(), cell_path, grid, k, name, base.smooth_file, smooth_sha256,
                              &expected_model);
    recorded.add_input(cell_path, io::sha256_of_file(cell_path));
  }

  // ΔL is a difference of maxima: the baseline is polished again from the macro model (the
  // subhalo dropped) of each of the best cells, so ΔL does not count how much further one
  // optimisation went than the other; and from the best cells' macro models that alone
  // already beat the baseline (ln L at each cell's macro model is one call per cell): there
  // the baseline's own search stopped short, and every cell's ΔL would carry that shortfall
  // (measured on the Delaunay-interpolated p1/smooth grid: cells whose subhalo had 10^6.5 Msun
  // 10 nats above a baseline BOBYQA had called converged).
  double base_logl = search_base_logl;
  io::Json base_point = max_likelihood_by_name(baseline);
  // The adapt image the baseline was fitted with, for the repolishes of the baseline and cells.
  const std::optional<AdaptImage> adapt =
      adapt_image_of_result(io::JsonNode(baseline, baseline_path));
  io::Json repolished = io::Json::array();
  std::vector<double> macro_logl(grid.cell_count(), std::nan(""));
  if (settings.polish_calls > 0 && settings.repolish_cells > 0) {
    auto cell_logl = [&](int k) { return cell_results[k]["max_log_likelihood"].get<double>(); };
    std::vector<io::Json> macro_points;
    for (const io::Json& cell : cell_results) macro_points.push_back(max_likelihood_by_name(cell));
    macro_logl = log_likelihoods_at("baseline at the cells' macro models", baseline["model"], macro_points,
                                    base.likelihood, dataset, adapt ? &*adapt : nullptr);
    std::vector<int> by_cell(grid.cell_count()), by_macro(grid.cell_count());
    for (int k = 0; k < grid.cell_count(); ++k) by_cell[k] = by_macro[k] = k;
    std::stable_sort(by_cell.begin(), by_cell.end(), [&](int a, int b) { return cell_logl(a) > cell_logl(b); });
    std::stable_sort(by_macro.begin(), by_macro.end(), [&](int a, int b) { return macro_logl[a] > macro_logl[b]; });
    std::vector<bool> done(grid.cell_count(), false);
    auto repolish = [&](int k, const char* reason) {
      done[k] = true;
      const io::Json polished =
          polish_from("baseline (from cell " + std::to_string(k) + ")", baseline["model"],
                      max_likelihood_by_name(cell_results[k]), baseline["posterior"],
                      settings.polish_calls, base.likelihood, dataset, adapt ? &*adapt : nullptr,
                      settings.polish_method);
      const double value = polished["max_log_likelihood"].get<double>();
      repolished.push_back({{"from_cell", k},
                            {"reason", reason},
                            {"cell_max_log_likelihood", cell_logl(k)},
                            {"start_log_likelihood", polished["start_log_likelihood"]},
                            {"max_log_likelihood", value},
                            {"calls", polished["calls"]},
                            {"converged", polished["converged"]},
                            {"restarts", polished["restarts"]},
                            {"max_likelihood", polished["max_likelihood"]}});
      if (value > base_logl) base_logl = value, base_point = polished["max_likelihood"];
    };
    for (int i = 0; i < std::min(settings.repolish_cells, grid.cell_count()); ++i) {
      const int k = by_cell[i];
      if (!(cell_logl(k) - base_logl > settings.repolish_above)) break;
      repolish(k, "best cell");
    }
    for (int i = 0; i < std::min(settings.repolish_cells, grid.cell_count()); ++i) {
      const int k = by_macro[i];
      if (!(macro_logl[k] > base_logl)) break;
      if (!done[k]) repolish(k, "macro model above the baseline");
    }
  }

  // The smooth fit's own maximum (the grid's start point) is a baseline point too: a baseline
  // search that ended below it (a nested one with few live points: 537 nats below on a user's
  // trial) would make every cell's Delta L that shortfall. One call; a polished baseline that
  // started from it is never below it.
  io::Json start_candidate = io::Json::object();
  if (base.start.is_object() && !base.start.empty()) {
    double start_logl = std::nan("");
    try {
      start_logl = log_likelihoods_at("baseline at the smooth fit's maximum", baseline["model"], {base.start},
                                      base.likelihood, dataset, adapt ? &*adapt : nullptr)
                       .front();
    } catch (const core::InputError&) {
      // The smooth result names other parameters than the baseline model (not a candidate).
    }
    start_candidate = {{"max_log_likelihood", std::isfinite(start_logl) ? io::Json(start_logl) : io::Json()}};
    if (std::isfinite(start_logl) && start_logl > base_logl) {
      base_logl = start_logl;
      base_point = base.start;
      start_candidate["used"] = true;
    }
  }

  // Each cell polished again from the best baseline point with its own best subhalo added
  // (SubhaloSearchSettings::repolish_cells_from_baseline_calls); the better maximum is the cell's.
  std::vector<io::Json> from_baseline(grid.cell_count());
  if (settings.repolish_cells_from_baseline_calls > 0) {
    for (int k = 0; k < grid.cell_count(); ++k) {
      io::Json start = base_point;
      const io::Json cell_point = max_likelihood_by_name(cell_results[k]);
      for (const auto& [key, value] : cell_point.items())
        if (key.rfind(name + ".", 0) == 0) start[key] = value;
      const io::Json polished =
          polish_from("cell " + std::to_string(k) + " (from the baseline)", cell_results[k]["model"], start,
                      cell_results[k]["posterior"], settings.repolish_cells_from_baseline_calls, base.likelihood,
                      dataset, adapt ? &*adapt : nullptr, settings.polish_method);
      const double own = cell_results[k]["max_log_likelihood"].get<double>();
      const bool kept = polished["max_log_likelihood"].get<double>() > own;
      from_baseline[k] = {{"start_log_likelihood", polished["start_log_likelihood"]},
                          {"max_log_likelihood", polished["max_log_likelihood"]},
                          {"calls", polished["calls"]},
                          {"converged", polished["converged"]},
                          {"max_likelihood", polished["max_likelihood"]},
                          {"own_max_log_likelihood", own},
                          {"kept", kept}};
      if (kept) {
        cell_results[k]["max_log_likelihood"] = polished["max_log_likelihood"];
        cell_results[k]["max_likelihood"] = polished["max_likelihood"];
      }
    }
  }

  io::Json out = io::make_document(kGridSchema, 1);
  out["dataset"] = {{"path", dataset.label}, {"sha256", dataset.sha256}};
  out["smooth"] = base.smooth_file;
  out["grid"] = grid.to_json();
  out["macro_model"] = base.model;
  out["subhalo_name"] = name;
  out["first_subhalo"] = base.first_subhalo;
  out["likelihood"] = base.likelihood.to_json();
  if (base.adapt) out["adapt_image"] = base.adapt->to_json();
  out["prior_passing"] = base.prior_passing;
  out["baseline"] = {{"max_log_likelihood", base_logl},
                     {"search_max_log_likelihood", search_base_logl},
                     {"repolished", repolished},
                     {"log_evidence", baseline["log_evidence"]},
                     {"log_evidence_error", baseline["log_evidence_error"]},
                     {"max_likelihood", base_point}};
  if (start_candidate.contains("used")) out["baseline"]["from_smooth_maximum"] = start_candidate["max_log_likelihood"];
  const int n = grid.cells_per_side;
  io::Image delta_logl(n, n), delta_logz(n, n), best_mass(n, n);
  io::Json cells = io::Json::array();
  int best = -1;
  double best_dl = -std::numeric_limits<double>::infinity();
  double wall = 0;
  std::vector<int> stalled;
  for (int k = 0; k < grid.cell_count(); ++k) {
    const io::Json& cell = cell_results[k];
    const CellBounds b = cell_bounds(grid, k);
    const double dl = cell["max_log_likelihood"].get<double>() - base_logl;
    const double dz = evidence_of(cell) - base_logz;
    const io::Json ml = max_likelihood_by_name(cell);
    io::Json entry = {{"index", k},
                      {"column", b.column},
                      {"row", b.row},
                      {"bounds", {b.x_min, b.x_max, b.y_min, b.y_max}},
                      {"max_log_likelihood", cell["max_log_likelihood"]},
                      {"delta_log_likelihood", dl},
                      {"log_evidence", cell["log_evidence"]},
                      {"delta_log_evidence", std::isfinite(dz) ? io::Json(dz) : io::Json()},
                      {"best", {{"x", ml[name + ".centre_x"]},
                                {"y", ml[name + ".centre_y"]},
                                {"log10_m200", std::log10(ml[name + ".m200"].get<double>())}}},
                      {"posterior", subhalo_summary(cell, name)},
                      {"calls", cell.value("calls", 0)},
                      {"wall_s", cell.value("wall_s", 0.0)}};
    // ln L of the cell's macro model with its subhalo dropped, against the baseline: how much
    // of the cell's ΔL its lens alone carries (null when the repolish is off or it failed).
    if (std::isfinite(macro_logl[k])) {
      entry["macro_log_likelihood"] = macro_logl[k];
      entry["delta_log_likelihood_macro"] = macro_logl[k] - base_logl;
    }
    if (!from_baseline[k].is_null()) entry["from_baseline"] = from_baseline[k];
    // A nested cell that ended stalled (sampler Settings::max_calls_per_new_point) has a
    // maximum that is only a lower bound and a posterior from a stuck live set.
    if (cell.value("termination", std::string()) == "stalled") {
      entry["stalled"] = true;
      stalled.push_back(k);
    }
    wall += cell.value("wall_s", 0.0);
    cells.push_back(entry);
    delta_logl(b.row, b.column) = dl;
    delta_logz(b.row, b.column) = dz;
    best_mass(b.row, b.column) = entry["best"]["log10_m200"].get<double>();
    if (dl > best_dl) {
      best_dl = dl;
      best = k;
    }
  }
  out["cells"] = cells;
  if (!stalled.empty()) {
    out["stalled_cells"] = stalled;
    std::string list;
    for (int k : stalled) list += (list.empty() ? "" : ", ") + std::to_string(k);
    std::cerr << "grid-search: warning: the search of cell" << (stalled.size() > 1 ? "s " : " ") << list
              << " stalled (its sampler found no new point); its Delta lnL is a lower bound\n";
  }
  out["max"] = {{"delta_log_likelihood", best_dl},
                {"cell", best},
                {"column", cells[best]["column"]},
                {"row", cells[best]["row"]},
                {"verdict", detection_verdict(best_dl)},
                {"best", cells[best]["best"]}};
  out["wall_s_cells"] = wall;
  out["provenance"] = recorded.to_json();

  // grid.fits: the maps with a WCS whose pixels are the cells (CDELT = cell size).
  {
    const std::string path = (fs::path(directory) / "grid.fits").string();
    io::AtomicOutput output(path);
    io::FitsWriter writer(output.temp_path(), recorded, path);
    writer.add_image("DELTA_LOGL", delta_logl, "", grid.cell_size());
    writer.add_image("DELTA_LOGZ", delta_logz, "", grid.cell_size());
    writer.add_image("BEST_LOG10_M200", best_mass, "log10 Msun", grid.cell_size());
    writer.close();
    output.commit();
  }
  io::write_json((fs::path(directory) / "grid.json").string(), out);
  return out;
}

io::Json grid_mesh_noise(const GridBase& base, const SubhaloSearchSettings& settings, const DatasetRef& dataset,
                         const std::string& directory, int seeds, const io::Provenance& provenance,
                         const std::function<void(const std::string&)>& progress) {
  const GridSpec& grid = settings.grid;
  const auto read = [&](const fs::path& path, const char* schema, int version) {
    return read_grid_part(path, schema, version, dataset, "a collected grid (--baseline, every --cell, then --collect)");
  };
  const std::string grid_path = (fs::path(directory) / "grid.json").string();
  const std::string baseline_path = (fs::path(directory) / "baseline.json").string();
  const io::Json collected = read(grid_path, kGridSchema, 1);
  const io::Json baseline = read(baseline_path, kResultSchema, kResultVersion);
  if (seeds < 1) {
    throw core::InputError(core::Location{"", "--mesh-noise"}, "the mesh noise needs at least one other mesh",
                           std::to_string(seeds), ">= 1 seeds");
  }
  const int count = grid.cell_count();
  if (static_cast<int>(collected["cells"].size()) != count) {
    throw DataError(core::Location{grid_path, "cells"}, "the grid has another number of cells than asked",
                    std::to_string(collected["cells"].size()), std::to_string(count) + " (--cells-per-side)");
  }
  // (contains() first: a const json's operator[] on a missing key is undefined.)
  const io::Json no_source;
  const bool has_source = baseline.contains("model") && baseline["model"].is_object() &&
                          baseline["model"].contains("source");
  const io::Json& source = has_source ? baseline["model"]["source"] : no_source;
  if (!source.is_object() || source_type_of(baseline["model"]) != "pixelised" || source.value("mesh", "") != "brightness") {
    throw DataError(core::Location{baseline_path, "model.source"},
                    "the mesh noise re-seeds a brightness (KMeans) mesh; this source has none",
                    source.is_object() ? source.value("type", "") + " " + source.value("mesh", "") : "none",
                    "a pixelised source with \"mesh\": \"brightness\"");
  }
  const std::optional<AdaptImage> adapt = adapt_image_of_result(io::JsonNode(baseline, baseline_path));
  if (!adapt) {
    throw DataError(core::Location{baseline_path, "adapt_image"}, "the baseline records no adapt image", {},
                    "the adapt image its brightness mesh was built from");
  }

  // The points collect_grid kept: the baseline's maximum over its search and repolishes (the
  // first strictly larger, as there), each cell's own maximum unless its repolish from the
  // baseline was kept.
  io::Json base_point = max_likelihood_by_name(baseline);
  double base_recorded = baseline["max_log_likelihood"].get<double>();
  for (const io::Json& repolish : collected["baseline"]["repolished"]) {
    if (repolish["max_log_likelihood"].get<double>() > base_recorded) {
      base_recorded = repolish["max_log_likelihood"].get<double>();
      base_point = repolish["max_likelihood"];
    }
  }
  if (base_recorded != collected["baseline"]["max_log_likelihood"].get<double>()) {
    throw DataError(core::Location{grid_path, "baseline.max_log_likelihood"},
                    "the grid's baseline maximum is none of its baseline's and repolishes' maxima",
                    core::to_string_exact(collected["baseline"]["max_log_likelihood"].get<double>()),
                    core::to_string_exact(base_recorded));
  }
  std::vector<io::Json> cell_points;
  std::vector<double> cell_recorded;
  io::Json cell_model;
  for (int k = 0; k < count; ++k) {
    const io::Json& entry = collected["cells"][k];
    const io::Json cell = read(fs::path(directory) / "cells" / (std::to_string(k) + ".json"), kResultSchema,
                               kResultVersion);
    if (k == 0) cell_model = cell["model"];
    const bool from_baseline = entry.contains("from_baseline") && entry["from_baseline"].value("kept", false);
    cell_points.push_back(from_baseline ? entry["from_baseline"]["max_likelihood"] : max_likelihood_by_name(cell));
    cell_recorded.push_back(entry["max_log_likelihood"].get<double>());
  }

  // One baseline and one cell evaluator a mesh: the cells' models differ only in their
  // subhalo's prior box, which the evaluation at a point does not read.
  const std::int64_t own_seed = source.value("kmeans_seed", std::int64_t{0});
  const auto evaluate = [&](std::int64_t seed, std::vector<double>& cells) {
    const io::Json keys = {{"kmeans_seed", seed}};
    const std::string tag = " (kmeans seed " + std::to_string(seed) + ")";
    cells = log_likelihoods_at("mesh noise: cells" + tag, with_source_keys(cell_model, keys), cell_points,
                               base.likelihood, dataset, &*adapt);
    return log_likelihoods_at("mesh noise: baseline" + tag, with_source_keys(baseline["model"], keys),
                              {base_point}, base.likelihood, dataset, &*adapt)[0];
  };
  std::vector<double> own_cells;
  const double own_base = evaluate(own_seed, own_cells);
  double own_difference = std::abs(own_base - base_recorded);
  for (int k = 0; k < count; ++k) own_difference = std::max(own_difference, std::abs(own_cells[k] - cell_recorded[k]));
  if (progress) {
    progress("mesh noise: the grid's own mesh gives back its maxima to " + core::to_string_exact(own_difference));
  }

  const int recorded_max_cell = collected["max"]["cell"].get<int>();
  std::vector<std::vector<double>> delta(count);  // [cell][seed], NaN where a mesh rejected a point
  std::vector<double> base_values, max_delta;
  io::Json per_seed = io::Json::array();
  for (int s = 1; s <= seeds; ++s) {
    const std::int64_t seed = own_seed + s;
    std::vector<double> cells;
    const double base_value = evaluate(seed, cells);
    double best = -std::numeric_limits<double>::infinity();
    int best_cell = -1;
    io::Json row = io::Json::array();
    for (int k = 0; k < count; ++k) {
      const double d = std::isfinite(base_value) && std::isfinite(cells[k]) ? cells[k] - base_value : std::nan("");
      delta[k].push_back(d);
      row.push_back(std::isfinite(d) ? io::Json(d) : io::Json());
      if (std::isfinite(d) && d > best) best = d, best_cell = k;
    }
    if (std::isfinite(base_value)) base_values.push_back(base_value);
    if (best_cell >= 0) max_delta.push_back(best);
    per_seed.push_back({{"kmeans_seed", seed},
                        {"baseline_log_likelihood", std::isfinite(base_value) ? io::Json(base_value) : io::Json()},
                        {"delta_log_likelihood", row},
                        {"max_delta_log_likelihood", best_cell >= 0 ? io::Json(best) : io::Json()},
                        {"max_cell", best_cell}});
    if (progress) {
      progress("mesh noise: seed " + std::to_string(s) + " of " + std::to_string(seeds) + ": max Delta L " +
               (best_cell >= 0 ? core::to_string_exact(best) : std::string("none")) + " in cell " +
               std::to_string(best_cell));
    }
  }

  // Mean, sd (n - 1) and how many of the values exceed each threshold.
  const auto summary = [](const std::vector<double>& all) {
    std::vector<double> v;
    for (double x : all)
      if (std::isfinite(x)) v.push_back(x);
    io::Json out = {{"meshes", v.size()}, {"rejected", all.size() - v.size()}};
    if (v.empty()) return out;
    double mean = 0;
    for (double x : v) mean += x;
    mean /= static_cast<double>(v.size());
    double ss = 0;
    for (double x : v) ss += (x - mean) * (x - mean);
    out["mean"] = mean;
    out["sd"] = v.size() > 1 ? std::sqrt(ss / static_cast<double>(v.size() - 1)) : 0.0;
    out["min"] = *std::min_element(v.begin(), v.end());
    out["max"] = *std::max_element(v.begin(), v.end());
    for (const double threshold : {5.0, 10.0}) {
      const auto above = std::count_if(v.begin(), v.end(), [&](double x) { return x > threshold; });
      out["fraction_above_" + std::to_string(static_cast<int>(threshold))] =
          static_cast<double>(above) / static_cast<double>(v.size());
    }
    return out;
  };
  io::Json cells = io::Json::array();
  for (int k = 0; k < count; ++k) {
    io::Json entry = summary(delta[k]);
    entry["index"] = k;
    entry["own_mesh_delta_log_likelihood"] = own_cells[k] - own_base;
    cells.push_back(entry);
  }

  io::Json out = io::make_document("sublens/mesh-noise", 1);
  out["dataset"] = {{"path", dataset.label}, {"sha256", dataset.sha256}};
  out["grid"] = grid_path;
  out["adapt_image"] = adapt->to_json();
  out["own_kmeans_seed"] = own_seed;
  out["seeds"] = seeds;
  out["own_mesh_max_abs_difference"] = own_difference;
  out["baseline"] = {{"own_mesh_log_likelihood", own_base}, {"other_meshes", summary(base_values)}};
  out["max"] = {{"recorded_delta_log_likelihood", collected["max"]["delta_log_likelihood"]},
                {"recorded_cell", recorded_max_cell},
                {"recorded_cell_other_meshes", summary(delta[recorded_max_cell])},
                {"grid_max_other_meshes", summary(max_delta)}};
  out["cells"] = cells;
  out["per_seed"] = per_seed;
  io::Provenance recorded = provenance;
  recorded.add_input(grid_path, io::sha256_of_file(grid_path));
  recorded.add_input(baseline_path, io::sha256_of_file(baseline_path));
  out["provenance"] = recorded.to_json();
  io::write_json((fs::path(directory) / "mesh_noise.json").string(), out);
  return out;
}

io::JsonNode refine_start_cell(const io::JsonNode& grid_result, const SubhaloSearchSettings& settings) {
  if (settings.refine_from_cell < 0) return grid_result.at("max");
  const io::JsonNode cells = grid_result.at("cells");
  if (settings.refine_from_cell >= static_cast<int>(cells.size())) {
    throw core::InputError(core::Location{grid_result.file(), "cells"}, "no such cell to refine from (--from-cell)",
                           std::to_string(settings.refine_from_cell),
                           "a cell index below " + std::to_string(cells.size()));
  }
  return cells.at(static_cast<std::size_t>(settings.refine_from_cell));
}

namespace {
// The index of the refine's start cell: grid.json's "max" names it "cell", a cells[] entry "index".
std::size_t start_cell_index(const io::JsonNode& start) {
  return static_cast<std::size_t>(start.has("cell") ? start.at("cell").integer() : start.at("index").integer());
}
}  // namespace

std::optional<std::string> refine_cell_input(const io::JsonNode& grid_result, const SubhaloSearchSettings& settings) {
  if (settings.refine_macro_priors != "cell") return std::nullopt;
  const std::size_t index = start_cell_index(refine_start_cell(grid_result, settings));
  const io::JsonNode entry = grid_result.at("cells").at(index);
  if (entry.has("from_baseline") && entry.at("from_baseline").raw().value("kept", false)) return std::nullopt;
  return (fs::path(grid_result.file()).parent_path() / "cells" / (std::to_string(index) + ".json")).string();
}

std::optional<std::string> refine_baseline_input(const io::JsonNode& grid_result, const SubhaloSearchSettings& settings) {
  if (settings.refine_positions != "baseline") return std::nullopt;
  return (fs::path(grid_result.file()).parent_path() / "baseline.json").string();
}

io::Json read_refine_baseline(const io::JsonNode& grid_result, const SubhaloSearchSettings& settings,
                              const DatasetRef& dataset) {
  const auto baseline_path = refine_baseline_input(grid_result, settings);
  if (!baseline_path) return io::Json();
  const io::Json baseline = read_grid_part(*baseline_path, kResultSchema, kResultVersion, dataset,
                                           "grid-search --baseline's baseline.json beside the grid (or --positions none)");
  // The very baseline the grid was collected from (its provenance names it), of its macro model.
  if (baseline["model"] != grid_result.at("macro_model").raw()) {
    throw DataError(core::Location{*baseline_path, "model"}, "the baseline's model is not the grid's macro model", {},
                    "the baseline.json this grid was collected from");
  }
  const std::string baseline_sha256 = io::sha256_of_file(*baseline_path);
  for (const io::Json& input : grid_result.raw().value("provenance", io::Json::object()).value("inputs", io::Json::array())) {
    const std::string path = input.value("path", "");
    if (fs::path(path).filename() == "baseline.json" && input.value("sha256", baseline_sha256) != baseline_sha256) {
      throw DataError(core::Location{*baseline_path, {}}, "the baseline was made again after the grid was collected",
                      "sha256 " + baseline_sha256, "the grid's recorded " + input.value("sha256", ""));
    }
  }
  return baseline;
}

namespace {

// The refine's start cell's maximum-likelihood point by name (macro model and subhalo): its
// second start's when the collect kept that (collect_grid), else its own search's, read from
// cells/<k>.json beside the grid (refine_cell_input).
io::Json start_cell_point(const io::JsonNode& grid_result, const io::JsonNode& start,
                          const SubhaloSearchSettings& settings, const DatasetRef& dataset) {
  if (const auto cell_path = refine_cell_input(grid_result, settings)) {
    return max_likelihood_by_name(read_grid_part(*cell_path, kResultSchema, kResultVersion, dataset,
                                                 "the grid's cells beside its grid.json (grid-search --cell)"));
  }
  return grid_result.at("cells").at(start_cell_index(start)).at("from_baseline").at("max_likelihood").raw();
}

}  // namespace

namespace {

// The grid's best no-subhalo point: "baseline.max_likelihood" of a grid collected since
// 2026-12-24; for an older grid the best of baseline.json's maximum and the repolished
// baselines' points it records (its maximum may have come from the smooth fit's maximum,
// which it does not record).
struct BaselinePoint {
  io::Json point;
  std::string label;
  bool is_grid_maximum = false;
};
BaselinePoint grid_baseline_point(const io::JsonNode& grid_result, const io::Json& baseline) {
  const io::Json& recorded = grid_result.at("baseline").raw();
  if (recorded.contains("max_likelihood")) return {recorded["max_likelihood"], "the grid's baseline maximum", true};
  const double grid_max = recorded["max_log_likelihood"].get<double>();
  BaselinePoint best{max_likelihood_by_name(baseline), "baseline.json's maximum", false};
  double best_logl = baseline["max_log_likelihood"].get<double>();
  for (const io::Json& repolish : recorded.value("repolished", io::Json::array())) {
    if (repolish.contains("max_likelihood") && repolish["max_log_likelihood"].get<double>() > best_logl) {
      best_logl = repolish["max_log_likelihood"].get<double>();
      best = {repolish["max_likelihood"], "the baseline repolished from cell " + repolish.value("from_cell", io::Json(-1)).dump(),
              false};
    }
  }
  best.is_grid_maximum = best_logl == grid_max;
  return best;
}

}  // namespace

io::Json run_refine(const io::JsonNode& grid_result, const SubhaloSearchSettings& settings, const DatasetRef& dataset,
                    const io::JsonNode* truth, const RunOptions& options, const std::string& directory,
                    const io::Provenance& provenance) {
  require_same_dataset(grid_result, dataset);
  const io::JsonNode best = refine_start_cell(grid_result, settings);
  const double x = best.at("best").at("x").number(), y = best.at("best").at("y").number();
  const GridSpec grid = GridSpec::from_json(grid_result.at("grid"));
  const std::string name = grid_result.string_or("subhalo_name", "subhalo");
  const double limit = image_half_size(dataset);
  // The macro model's priors, passed from the smooth fit, are centred on the start cell's
  // maximum (the paper's software took the refine's priors "from the grid result", notes §7):
  // a subhalo moves the lens it is fitted with, and priors kept at the smooth fit's medians
  // would pull the refine back along the lens-subhalo degeneracy (full-size parametric grids:
  // the best cells' lens and source up to 2.8 prior sd from those medians; pixelised < 0.8).
  const bool from_cell = settings.refine_macro_priors == "cell";
  const io::Json macro = from_cell ? recentred_priors(grid_result.at("macro_model").raw(),
                                                      start_cell_point(grid_result, best, settings, dataset))
                                   : grid_result.at("macro_model").raw();
  const io::Json model = with_extra_mass(macro, subhalo_profile_refine(grid, x, y, settings.refine_position_sigma, limit, name));
  model::LikelihoodSettings likelihood = model::LikelihoodSettings::from_json(grid_result.at("likelihood"));
  const SearchSampling sampling = search_sampling(settings, settings.refine_live_points);
  const std::optional<AdaptImage> adapt = adapt_image_of_result(grid_result);
  io::Json positions_record;
  if (const auto baseline_path = refine_baseline_input(grid_result, settings)) {
    const io::Json baseline = read_refine_baseline(grid_result, settings, dataset);
    const BaselinePoint base = grid_baseline_point(grid_result, baseline);
    PositionsSettings positions_settings;
    positions_settings.minimum_threshold = settings.refine_positions_minimum_threshold;
    const PositionsOfFit positions = positions_threshold_of(*baseline_path, grid_result.at("macro_model").raw(),
                                                            base.point, likelihood, dataset,
                                                            adapt ? &*adapt : nullptr, positions_settings);
    likelihood.positions = positions.positions;
    positions_record = positions.record;
    positions_record["baseline_point"] = base.label;
    // The grid's baseline (its maximum and evidence) was made without the threshold; its
    // maximum passes it when it is the point the positions come from.
    positions_record["grid_baseline_maximum_passes"] =
        base.is_grid_maximum ? io::Json(true) : io::Json("not known: the grid's maximum point is not recorded");
    if (!options.quiet) std::cerr << "refine: positions threshold " << positions.record.dump() << std::endl;
  }
  RunOptions refine_options = options;
  refine_options.reuse_requires_samples = true;  // Fig. 7 is drawn from the refine's samples
  const io::Json result = run_search("refine_search", model, sampling, likelihood, dataset, refine_options, directory,
                                     provenance, adapt ? &*adapt : nullptr);

  io::Json out = io::make_document(kRefineSchema, 1);
  out["dataset"] = {{"path", dataset.label}, {"sha256", dataset.sha256}};
  out["grid"] = grid_result.file();
  out["subhalo_name"] = name;
  out["start"] = {{"x", x}, {"y", y}, {"sigma", settings.refine_position_sigma},
                  {"macro_priors", from_cell ? "centred on the start cell's maximum" : "the smooth fit's"}};
  if (settings.refine_from_cell >= 0) out["start"]["from_cell"] = settings.refine_from_cell;
  out["positions"] = positions_record.is_null() ? io::Json("none") : positions_record;
  if (likelihood.positions.enabled()) {
    // The whole search's (the checkpoint carries the count across a resume; "partial" when
    // it resumed from a checkpoint written before that).
    out["positions"]["rejections"] = result.value("positions_rejections", io::Json(0));
    if (result.value("rejection_counts_partial", false)) out["positions"]["rejections_partial"] = true;
    // The refine's own best lens traced: inside the threshold, as every accepted point.
    const lensing::LensModel best = lensing::LensModel::from_json(
        io::JsonNode(result["max_likelihood_model"], (fs::path(directory) / "refine_search.json").string(),
                     "max_likelihood_model"),
        lensing::SourcePolicy::kIgnore);
    out["positions"]["max_separation_at_refine"] =
        model::PositionsCheck(likelihood.positions).max_separation(best.context(), best.mass_specs());
  }
  out["posterior"] = subhalo_summary(result, name);
  out["log_evidence"] = result["log_evidence"];
  out["max_log_likelihood"] = result["max_log_likelihood"];
  // ΔL is a difference of maxima, as in collect_grid: the baseline is also evaluated at the
  // refine's maximum-likelihood lens (its subhalo dropped) and polished from there, and the
  // better of that and the grid's baseline is the refine's. A nested search over lens and
  // subhalo can take the lens further uphill than the grid's optimised baseline reached, and
  // without this that gain reads as the subhalo's (full-size p2/m5e9 eBPL + pixelised: ΔL 40.1
  // against the grid's baseline with the subhalo at its 10^6 Msun prior edge).
  const double grid_base_logl = grid_result.at("baseline").at("max_log_likelihood").number();
  const io::Json refine_point = max_likelihood_by_name(result);
  io::Json from_refine;
  if (settings.polish_calls > 0) {
    const io::Json polished = polish_from("baseline (from the refine's lens)", macro, refine_point,
                                          result["posterior"], settings.polish_calls, likelihood, dataset,
                                          adapt ? &*adapt : nullptr, settings.polish_method);
    from_refine = {{"start_log_likelihood", polished["start_log_likelihood"]},
                   {"max_log_likelihood", polished["max_log_likelihood"]},
                   {"calls", polished["calls"]},
                   {"converged", polished["converged"]},
                   {"max_likelihood", polished["max_likelihood"]}};
  } else {
    const double start = log_likelihoods_at("baseline at the refine's lens", macro, {refine_point}, likelihood,
                                            dataset, adapt ? &*adapt : nullptr)
                             .front();
    from_refine = {{"start_log_likelihood", start}, {"max_log_likelihood", start}, {"calls", 1}};
  }
  const double from_refine_logl = from_refine["max_log_likelihood"].get<double>();
  const double base_logl = std::isfinite(from_refine_logl) ? std::max(grid_base_logl, from_refine_logl) : grid_base_logl;
  out["baseline"] = {{"max_log_likelihood", base_logl},
                     {"grid_max_log_likelihood", grid_base_logl},
                     {"from_refine", from_refine}};
  out["delta_log_likelihood"] = result["max_log_likelihood"].get<double>() - base_logl;
  out["delta_log_likelihood_grid_baseline"] = result["max_log_likelihood"].get<double>() - grid_base_logl;
  // An optimised grid's baseline has no evidence (cell_search "optimise"): Delta ln Z is null.
  const io::JsonNode base_logz = grid_result.at("baseline").at("log_evidence");
  out["delta_log_evidence"] = base_logz.raw().is_number()
                                  ? io::Json(result["log_evidence"].get<double>() - base_logz.number())
                                  : io::Json();
  // The threshold sets L = 0 only where the lens misses the positions, where L is negligible
  // anyway, so the two evidences differ by little; the record says which was constrained.
  if (likelihood.positions.enabled() && base_logz.raw().is_number())
    out["delta_log_evidence_terms"] = "the refine's evidence with the positions threshold, the grid baseline's without";
  out["calls"] = result["calls"];
  out["wall_s"] = result["wall_s"];
  // What a second-subhalo grid needs (grid-search --with-subhalo): the model with its priors
  // and the posterior of every parameter, macro ones included.
  out["search"] = {{"file", "refine_search.json"}, {"model", result["model"]}, {"posterior", result["posterior"]}};
  if (truth) {
    // The true subhalo: of the truth model's nfw_m200 entries named "subhalo*" (simulate's
    // truth.json; a second one comes from an extra --lens file), the one nearest the refined
    // median position, so a second-subhalo refine is checked against the subhalo it found.
    const io::Json& post = out["posterior"];
    const double mx = post["subhalo.centre_x"]["median"].get<double>();
    const double my = post["subhalo.centre_y"]["median"].get<double>();
    const auto subhalo = imaging::nearest_injected_subhalo(*truth, mx, my);
    io::Json t = io::Json::object();
    if (!subhalo) {
      t["subhalo"] = false;
    } else {
      const double centre[2] = {subhalo->centre_x, subhalo->centre_y};
      const double log_m = std::log10(subhalo->m200);
      t["subhalo"] = true;
      t["name"] = subhalo->name;
      t["distance"] = std::hypot(centre[0] - mx, centre[1] - my);
      t["x"] = centre[0];
      t["y"] = centre[1];
      t["log10_m200"] = log_m;
      auto inside = [](const io::Json& entry, const char* interval, double value) {
        return entry[interval][0].get<double>() <= value && value <= entry[interval][1].get<double>();
      };
      const std::pair<const char*, double> truths[] = {
          {"subhalo.centre_x", centre[0]}, {"subhalo.centre_y", centre[1]}, {"subhalo.log10_m200", log_m}};
      for (const auto& [key, value] : truths) {
        t["inside_68"][key] = inside(post[key], "interval_68", value);
        t["inside_99"][key] = inside(post[key], "interval_99", value);
      }
      t["log10_m200_inside_99"] = t["inside_99"]["subhalo.log10_m200"];
      t["mass_bias_factor"] = std::pow(10.0, post["subhalo.log10_m200"]["median"].get<double>() - log_m);
    }
    out["truth"] = t;
  }
  out["provenance"] = provenance.to_json();
  io::write_json((fs::path(directory) / "refine.json").string(), out);
  return out;
}

}  // namespace sublens::pipeline
