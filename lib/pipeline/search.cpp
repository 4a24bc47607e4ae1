#include "pipeline/search.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <iostream>

#include "core/error.hpp"
#include "core/glob.hpp"
#include "imaging/mask.hpp"
#include "inversion/pixelisation.hpp"
#include "io/atomic_output.hpp"
#include "io/fits.hpp"
#include "lensing/image_positions.hpp"
#include "lensing/lens_model.hpp"
#include "lensing/tracer.hpp"
#include "model/pixelised_likelihood.hpp"
#include "optimize/bobyqa.hpp"
#include "sampler/random.hpp"
#include "optimize/nelder_mead.hpp"
#include "sampler/nested.hpp"
#include "sampler/prior.hpp"

namespace sublens::pipeline {

namespace fs = std::filesystem;

namespace {

// A point given by name as the evaluator's parameter vector (other names are ignored).
std::vector<double> theta_by_names(const std::vector<std::string>& names, const io::Json& point,
                                   const core::Location& where) {
  std::vector<double> theta(names.size());
  for (std::size_t p = 0; p < names.size(); ++p) {
    if (!point.contains(names[p]))
      throw core::DataError(core::Location{where.file, where.item + names[p]},
                            "a point lacks a parameter of the model", {}, "a value for every free parameter");
    theta[p] = point[names[p]].get<double>();
  }
  return theta;
}

// A per-search seed derived from the run's seed and the search's name (FNV-1a), so two
// searches of one pipeline never share random streams and a rerun reproduces each.
std::uint64_t search_seed(std::uint64_t seed, const std::string& name) {
  std::uint64_t hash = 1469598103934665603ull ^ seed;
  for (unsigned char c : name) {
    hash ^= c;
    hash *= 1099511628211ull;
  }
  return hash;
}

profiles::ProfileContext context_of(const model::ModelParameterisation& model) {
  profiles::ProfileContext context;
  context.z_lens = model.z_lens();
  context.z_source = model.z_source();
  context.cosmology = model.cosmology();
  return context;
}

// The likelihood of one search: the model, its parametric or pixelised likelihood and the
// priors of its free parameters, built once and called by the sampler and the polish.
struct SearchEvaluator {
  model::ModelParameterisation model;
  io::Json model_json;
  std::unique_ptr<model::PixelisedLikelihood> pixelised;
  std::unique_ptr<model::ImagingLikelihood> parametric;
  std::vector<sampler::Prior> priors;
  bool positions_enabled = false;

  double operator()(const std::vector<double>& theta) const {
    return pixelised ? pixelised->log_likelihood(model, theta.data()) : parametric->log_likelihood(model, theta.data());
  }
  std::vector<std::string> names() const { return pixelised ? pixelised->names(model) : model.names(); }
};

std::unique_ptr<SearchEvaluator> make_evaluator(const std::string& name, const io::Json& model_json,
                                                const model::LikelihoodSettings& likelihood_settings,
                                                const DatasetRef& dataset, const std::string& directory,
                                                const AdaptImage* adapt) {
  auto evaluator = std::unique_ptr<SearchEvaluator>(new SearchEvaluator{
      model::ModelParameterisation::from_json(io::JsonNode(model_json, directory + "/" + name, "model")), model_json,
      nullptr, nullptr, {}});
  evaluator->positions_enabled = likelihood_settings.positions.enabled();
  const model::ModelParameterisation& model = evaluator->model;
  // A pixelised source (model "source": {"type": "pixelised", ...}) is fitted by the evidence
  // of a source inversion, whose regularisation priors follow the model's free parameters.
  if (model::PixelisedSourceSpec::is_pixelised(model.source_json())) {
    evaluator->pixelised = std::make_unique<model::PixelisedLikelihood>(*dataset.dataset, model, likelihood_settings);
    if (adapt) {
      configure_likelihood(*evaluator->pixelised, *adapt);
    } else if (evaluator->pixelised->source().needs_adapt_image()) {
      throw core::InputError(core::Location{directory + "/" + name, "adapt_image_from"},
                             "search " + name + ": the brightness mesh / adaptive regularisation needs an adapt image",
                             "none", "\"adapt_image_from\": an earlier search of the pipeline");
    }
  } else {
    evaluator->parametric = std::make_unique<model::ImagingLikelihood>(*dataset.dataset, likelihood_settings);
  }
  const std::vector<model::FreeParameter> free_parameters =
      evaluator->pixelised ? evaluator->pixelised->free_parameters(model) : model.free_parameters();
  for (const auto& parameter : free_parameters) {
    evaluator->priors.push_back(
        sampler::parse_prior(io::JsonNode(parameter.prior, parameter.where.file, parameter.where.item)));
  }
  if (evaluator->priors.empty()) {
    throw core::DataError(core::Location{directory + "/" + name, "model"}, "the search has no free parameters");
  }
  return evaluator;
}

// ln L at theta, with a point the likelihood rejects (core::NumericalError) or a non-finite
// value counted as -inf: how every polish, screening and re-evaluation here treats them.
double log_likelihood_or_rejected(const SearchEvaluator& likelihood, const std::vector<double>& theta) {
  try {
    const double value = likelihood(theta);
    return std::isfinite(value) ? value : -std::numeric_limits<double>::infinity();
  } catch (const core::NumericalError&) {
    return -std::numeric_limits<double>::infinity();
  }
}

struct Polished {
  std::vector<double> theta;
  double log_likelihood = 0;
  std::int64_t calls = 0;
  bool converged = false;
  int restarts = 0;
};

// Maximises ln L in the unit cube of the free parameters from `start` (a full parameter
// vector) with per-free-parameter unit steps; points the likelihood rejects count as +inf.
// ΔL is a difference of maxima, so both sides of it are polished. `method`: "nelder_mead"
// (with restarts) or "bobyqa" (Powell's quadratic models; converges where Nelder-Mead in 21
// dimensions crawls).
Polished polish_maximum(const SearchEvaluator& evaluate, const std::vector<double>& start,
                        const std::vector<double>& unit_step, std::int64_t calls, const std::string& method) {
  std::vector<std::size_t> free;
  for (std::size_t i = 0; i < evaluate.priors.size(); ++i) {
    if (!evaluate.priors[i].is_fixed()) free.push_back(i);
  }
  std::vector<double> unit_start, step;
  for (std::size_t k = 0; k < free.size(); ++k) {
    unit_start.push_back(evaluate.priors[free[k]].to_unit(start[free[k]]));
    step.push_back(unit_step[free[k]]);
  }
  auto theta_of = [&](const std::vector<double>& unit) {
    std::vector<double> theta = start;
    for (std::size_t k = 0; k < free.size(); ++k) theta[free[k]] = evaluate.priors[free[k]].from_unit(unit[k]);
    return theta;
  };
  auto negative_log_likelihood = [&](const std::vector<double>& unit) {
    return -log_likelihood_or_rejected(evaluate, theta_of(unit));
  };
  auto polished = [&](const auto& run) {
    return Polished{theta_of(run.x), -run.f, run.calls, run.converged, run.restarts};
  };
  if (method == "bobyqa") {
    optimize::BobyqaSettings settings;
    settings.max_calls = calls;
    return polished(optimize::bobyqa_unit_cube(negative_log_likelihood, unit_start, step, settings));
  }
  if (method != "nelder_mead") {
    throw core::InputError(core::Location{"", "polish_method"}, "unknown polish method", "\"" + method + "\"",
                           "nelder_mead or bobyqa");
  }
  optimize::NelderMeadSettings nm;
  nm.max_calls = calls;
  return polished(optimize::nelder_mead_unit_cube(negative_log_likelihood, unit_start, step, nm));
}

// The first polish step of a parameter in the unit cube: twice its posterior sd there (at
// most 0.1), when `posterior` (name -> {median, sd}) has it; `fallback` otherwise.
double posterior_unit_step(const sampler::Prior& prior, const std::string& name, double value,
                           const io::Json& posterior, double fallback) {
  if (!posterior.is_object() || !posterior.contains(name)) return fallback;
  const io::Json& entry = posterior[name];
  const char* key = entry.contains("sd") ? "sd" : "sd_carried";  // an optimised search's carried width
  if (!entry.contains(key)) return fallback;
  const double median = entry.value("median", value);
  const double sd = entry[key].get<double>();
  return std::clamp(2.0 * std::abs(prior.to_unit(median + sd) - prior.to_unit(median)), 1e-7, 0.1);
}

// Two results' adapt images are the same when their contents are (search, checksum, HDU,
// floor): the file's path names the folder it was made in, and a search copied from another
// folder (--reuse-from: the pixelised chains share their source searches) names that one.
bool same_adapt_image(io::Json a, io::Json b) {
  if (a.is_object()) a.erase("file");
  if (b.is_object()) b.erase("file");
  return a == b;
}

io::Json named(const std::vector<std::string>& names, const std::vector<double>& values) {
  io::Json out = io::Json::object();
  for (std::size_t p = 0; p < names.size() && p < values.size(); ++p) out[names[p]] = values[p];
  return out;
}

}  // namespace

io::Json AdaptImage::to_json() const {
  return {{"search", search}, {"file", file}, {"sha256", sha256}, {"hdu", "MODEL"}, {"floor_fraction", floor_fraction}};
}

AdaptImage read_adapt_image(const std::string& search, const std::string& directory) {
  AdaptImage adapt;
  adapt.search = search;
  adapt.file = (fs::path(directory) / (search + ".fit.fits")).string();
  if (!fs::exists(adapt.file)) {
    throw core::InputError(core::Location{adapt.file, "MODEL"}, "the adapt image's fit file is missing", {},
                           "the best fit written by search " + search);
  }
  adapt.sha256 = io::sha256_of_file(adapt.file);
  adapt.model = io::FitsReader(adapt.file).read_image("MODEL");
  return adapt;
}

std::optional<AdaptImage> adapt_image_of_result(const io::JsonNode& result) {
  if (!result.has("adapt_image")) return std::nullopt;
  const io::JsonNode entry = result.at("adapt_image");
  AdaptImage adapt;
  adapt.search = entry.at("search").string();
  adapt.file = entry.at("file").string();
  adapt.sha256 = entry.at("sha256").string();
  adapt.floor_fraction = entry.number_or("floor_fraction", adapt.floor_fraction);
  std::string path = adapt.file;
  if (!fs::exists(path)) {
    // The run directory may have moved: look next to the result file.
    path = (fs::path(result.file()).parent_path() / fs::path(adapt.file).filename()).string();
  }
  if (!fs::exists(path)) {
    throw core::InputError(core::Location{result.file(), "adapt_image.file"}, "the adapt image's fit file is missing",
                           adapt.file, "the fit FITS of search " + adapt.search);
  }
  const std::string sha = io::sha256_of_file(path);
  if (sha != adapt.sha256) {
    throw core::DataError(core::Location{result.file(), "adapt_image.sha256"},
                          "the adapt image's fit file changed since the result was made",
                          sha.substr(0, 16) + "... of " + path, adapt.sha256.substr(0, 16) + "...");
  }
  adapt.model = io::FitsReader(path).read_image(entry.string_or("hdu", "MODEL"));
  return adapt;
}

void configure_likelihood(model::PixelisedLikelihood& likelihood, const AdaptImage& adapt) {
  const auto& pixels = likelihood.problem().image().masked_pixels;
  std::vector<double> masked;
  masked.reserve(pixels.size());
  for (int pixel : pixels) {
    if (pixel >= adapt.model.size()) {
      throw core::InputError(core::Location{adapt.file, "MODEL"}, "the adapt image is smaller than the dataset",
                             std::to_string(adapt.model.cols()) + " x " + std::to_string(adapt.model.rows()),
                             "the dataset's field");
    }
    masked.push_back(adapt.model.data()[pixel]);
  }
  double peak = 0;
  for (double v : masked) peak = std::max(peak, v);
  if (!(peak > 0)) {
    throw core::InputError(core::Location{adapt.file, "MODEL"}, "the adapt image has no positive pixel in the mask",
                           "max " + std::to_string(peak), "a model image of the lensed source");
  }
  likelihood.set_adapt_image(inversion::adapt_image_with_floor(masked, adapt.floor_fraction));
}

void configure_likelihood_from_result(model::PixelisedLikelihood& likelihood, const io::JsonNode& result) {
  const std::optional<AdaptImage> adapt = adapt_image_of_result(result);
  if (adapt) {
    configure_likelihood(likelihood, *adapt);
  } else if (likelihood.source().needs_adapt_image()) {
    throw core::InputError(core::Location{result.file(), "adapt_image"},
                           "the pixelised source needs an adapt image and the result names none", {},
                           "a result of a pipeline search with \"adapt_image_from\"");
  }
}

void require_same_dataset(const io::JsonNode& result, const DatasetRef& dataset) {
  const std::string sha = result.at("dataset").at("sha256").string();
  if (sha != dataset.sha256) {
    throw core::DataError(core::Location{result.file(), "dataset.sha256"},
                          "the result was made from another dataset", sha.substr(0, 16) + "...",
                          dataset.sha256.substr(0, 16) + "... of " + dataset.label);
  }
}

model::LikelihoodSettings likelihood_settings(const Pipeline& pipeline, const SearchSpec& search) {
  io::Json merged = pipeline.likelihood.is_object() ? pipeline.likelihood : io::Json::object();
  if (search.likelihood.is_object()) {
    for (auto it = search.likelihood.begin(); it != search.likelihood.end(); ++it) merged[it.key()] = it.value();
  }
  return model::LikelihoodSettings::from_json(io::JsonNode(merged, pipeline.file, "likelihood"));
}

// The result's maximum-likelihood model, the inversion's rejections (pixelised), the best
// fit's chi^2 and DIR/<name>.fit.fits (model, residual, normalised residual, mask images).
void write_best_fit(const SearchEvaluator& evaluator, const std::vector<double>& best, const std::string& name,
                    const DatasetRef& dataset, const RunOptions& options, const std::string& directory,
                    const io::Provenance& provenance, const io::Json& adapt_json, io::Json& result) {
  const model::ModelParameterisation& model = evaluator.model;
  const std::unique_ptr<model::PixelisedLikelihood>& pixelised = evaluator.pixelised;
  const std::unique_ptr<model::ImagingLikelihood>& parametric = evaluator.parametric;
  const std::vector<std::string> names = evaluator.names();
  io::Json best_model = model.instance_json(best.data());
  if (pixelised) {
    // The source entry with its coefficients at their maximum-likelihood values ("source_from").
    best_model["source"] = pixelised->source().instance_json(model.source_json(),
                                                             best.data() + pixelised->model_parameter_count());
    if (!adapt_json.is_null()) result["adapt_image"] = adapt_json;
    const auto rejections = pixelised->rejections();
    io::Json rejected = {{"count", rejections.count}};
    if (rejections.count > 0) {
      io::Json at = io::Json::object();
      for (std::size_t p = 0; p < names.size() && p < rejections.first_theta.size(); ++p) at[names[p]] = rejections.first_theta[p];
      rejected["first"] = {{"message", rejections.first_message}, {"parameters", at}};
      if (!options.quiet) {
        std::fprintf(stderr, "search %s: the inversion rejected %ld points; the first: %s at %s\n", name.c_str(),
                     rejections.count, rejections.first_message.c_str(), at.dump().c_str());
      }
    }
    result["inversion_rejections"] = rejected;
  }
  // The points the positions threshold rejected (the refine's; model/positions.hpp).
  if (evaluator.positions_enabled) {
    result["positions_rejections"] = pixelised ? pixelised->positions_rejections() : parametric->positions_rejections();
  }
  result["max_likelihood_model"] = best_model;

  // The best fit's images and chi^2.
  model::FitImages images;
  io::Json evidence_terms;
  if (pixelised) {
    const model::PixelisedFit fit = pixelised->fit(model, best.data());
    images = fit.images;
    // ln Z = -(chi^2 + s^T H s + ln det(F+H) - ln det H + sum ln 2 pi sigma^2) / 2 term by term,
    // to tell a mass preferred by the data (chi^2) from one preferred by the source prior.
    const inversion::InversionResult& terms = fit.inversion;
    evidence_terms = {{"chi_squared", terms.chi2},
                      {"regularisation", terms.regularisation_term},
                      {"log_det_curvature_regularisation", terms.log_det_curvature_reg},
                      {"log_det_regularisation", terms.log_det_reg},
                      {"noise_normalisation", terms.noise_normalisation},
                      {"log_evidence", terms.log_evidence}};
  } else {
    std::vector<profiles::ProfileSpec> mass, source;
    model.mass_instance(best.data(), mass);
    model.source_instance(best.data(), source);
    images = parametric->images(context_of(model), mass, source);
  }
  result["fit"] = {{"chi_squared", images.chi_squared},
                   {"pixels", images.pixels},
                   {"chi_squared_per_pixel", images.chi_squared / static_cast<double>(images.pixels)},
                   {"log_likelihood", images.log_likelihood}};
  if (!evidence_terms.is_null()) result["fit"]["evidence_terms"] = evidence_terms;
  result["provenance"] = provenance.to_json();

  fs::create_directories(directory);
  {
    const std::string path = (fs::path(directory) / (name + ".fit.fits")).string();
    io::AtomicOutput output(path);
    io::FitsWriter writer(output.temp_path(), provenance, path);
    const double scale = dataset.dataset->pixel_scale;
    writer.add_image("MODEL", images.model, "e-/pix/s", scale);
    writer.add_image("RESIDUAL", images.residual, "e-/pix/s", scale);
    writer.add_image("NORMALISED_RESIDUAL", images.normalised_residual, "", scale);
    writer.add_image("MASK", images.mask, "", scale);
    writer.close();
    output.commit();
  }
}

// A reused search whose fit file is missing (a folder of result JSONs alone, e.g. a fresh
// clone's committed results/) gets it back from its maximum-likelihood point: the same images
// (the likelihood is deterministic) under the search's own provenance, so the file is
// byte-identical to the one first written and the next search's adapt-image checksum still
// matches its result's. The samples cannot be remade and stay missing.
void restore_missing_fit(const std::string& name, const io::Json& found, const io::Json& model_json,
                         const model::LikelihoodSettings& likelihood_settings, const DatasetRef& dataset,
                         const RunOptions& options, const std::string& directory, const AdaptImage* adapt,
                         const io::Json& adapt_json) {
  const fs::path fit_path = fs::path(directory) / (name + ".fit.fits");
  if (fs::exists(fit_path)) return;
  const std::string where = (fs::path(directory) / (name + ".json")).string();
  if (!found.contains("provenance") || !found.contains("max_likelihood")) {
    throw core::DataError(core::Location{where, "provenance"},
                          "a reused search without its fit file has no provenance or maximum to remake it from");
  }
  const std::unique_ptr<SearchEvaluator> evaluator =
      make_evaluator(name, model_json, likelihood_settings, dataset, directory, adapt);
  const std::vector<double> best =
      theta_by_names(evaluator->names(), max_likelihood_by_name(found), {where, "max_likelihood."});
  const io::Provenance provenance = io::Provenance::from_json(io::JsonNode(found["provenance"], where, "provenance"));
  io::Json remade = found;
  write_best_fit(*evaluator, best, name, dataset, options, directory, provenance, adapt_json, remade);
  if (!options.quiet) {
    const double now = remade["fit"].value("log_likelihood", 0.0);
    std::cerr << name << ": remade its missing fit file from the maximum-likelihood point (ln L " << now;
    if (!found.contains("fit")) {
      std::cerr << "; the result recorded none)\n";
    } else {
      const double recorded = found["fit"].value("log_likelihood", 0.0);
      std::cerr << (std::abs(now - recorded) <= 1e-9 * std::max(1.0, std::abs(recorded))
                        ? ", as recorded)\n"
                        : ", recorded " + std::to_string(recorded) + ": the likelihood has changed since)\n");
    }
  }
}

std::string source_type_of(const io::Json& model) {
  const auto source = model.find("source");
  return source != model.end() && source->is_object() ? source->value("type", std::string()) : std::string();
}

io::Json with_source_keys(io::Json model, const io::Json& keys) {
  for (const auto& [key, value] : keys.items()) model["source"][key] = value;
  return model;
}

// SearchSampling::search == "optimise": the polish from every start, the best kept; a result
// with the maximum ln L and no evidence (log_evidence null) or posterior beyond that point.
// With `surrogate` (SearchSampling::surrogate_source), the screening and the polish runs use
// it, and its best point is then polished on `evaluator`, whose ln L the result reports.
io::Json optimise_search(const std::string& name, const SearchEvaluator& evaluator, const SearchSampling& sampling,
                         const model::LikelihoodSettings& likelihood_settings, const DatasetRef& dataset,
                         const RunOptions& options, const std::string& directory, const io::Provenance& provenance,
                         const io::Json& adapt_json, const fs::path& result_path,
                         const SearchEvaluator* surrogate = nullptr) {
  const auto clock_start = std::chrono::steady_clock::now();
  const std::vector<std::string> names = evaluator.names();
  if (surrogate && surrogate->names() != names) {
    throw core::InputError(core::Location{directory + "/" + name, "surrogate_source"},
                           "the surrogate likelihood's model has other free parameters than the search's");
  }
  const SearchEvaluator& search_on = surrogate ? *surrogate : evaluator;
  if (!sampling.starts.is_array() || sampling.starts.empty()) {
    throw core::InputError(core::Location{directory + "/" + name, "starts"}, "an optimised search needs starting points");
  }
  if (sampling.polish_calls <= 0) {
    throw core::InputError(core::Location{directory + "/" + name, "polish_calls"},
                           "an optimised search needs a positive call budget per start");
  }
  // The starts as parameter vectors, with their first steps.
  std::vector<std::vector<double>> starts;
  std::vector<double> step(names.size(), 0.01);
  for (std::size_t s = 0; s < sampling.starts.size(); ++s) {
    starts.push_back(theta_by_names(names, sampling.starts[s], {directory + "/" + name, "starts[" + std::to_string(s) + "]."}));
  }
  for (std::size_t p = 0; p < names.size(); ++p) {
    step[p] = posterior_unit_step(evaluator.priors[p], names[p], starts[0][p], sampling.start_posterior, step[p]);
    if (sampling.start_steps.contains(names[p])) step[p] = sampling.start_steps[names[p]].get<double>();
  }
  auto log_likelihood_on_search = [&](const std::vector<double>& theta) {
    return log_likelihood_or_rejected(search_on, theta);
  };
  std::int64_t calls = 0;
  io::Json screening = io::Json();
  if (sampling.screen_draws > 0) {
    std::vector<std::size_t> screened;
    // Entries are names or globs ("*": every free parameter); each must match one.
    for (const auto& entry : sampling.screen_parameters) {
      const std::string pattern = entry.get<std::string>();
      bool matched = false;
      for (std::size_t p = 0; p < names.size(); ++p) {
        if (!core::glob_match(pattern, names[p])) continue;
        matched = true;
        if (std::find(screened.begin(), screened.end(), p) == screened.end()) screened.push_back(p);
      }
      if (!matched) {
        throw core::DataError(core::Location{directory + "/" + name, "screen_parameters"},
                              "a screened parameter is not a free parameter of the model", pattern);
      }
    }
    sampler::Random random(search_seed(options.seed, name), sampler::StreamPurpose::kScreen, 0);
    std::vector<std::pair<double, std::vector<double>>> candidates;
    for (const auto& theta : starts) candidates.emplace_back(log_likelihood_on_search(theta), theta);
    for (int d = 0; d < sampling.screen_draws; ++d) {
      std::vector<double> theta = starts[0];
      for (std::size_t p : screened) theta[p] = search_on.priors[p].from_unit(random.uniform());
      candidates.emplace_back(log_likelihood_on_search(theta), std::move(theta));
    }
    calls += static_cast<std::int64_t>(candidates.size());
    std::stable_sort(candidates.begin(), candidates.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
    int from_draws = 0;
    for (std::size_t s = 0; s < std::min(candidates.size(), std::max<std::size_t>(starts.size(), sampling.polish_starts)); ++s) {
      from_draws += std::find(starts.begin(), starts.end(), candidates[s].second) == starts.end();
    }
    const std::size_t keep = std::min(candidates.size(), sampling.polish_starts > 0
                                                             ? static_cast<std::size_t>(sampling.polish_starts)
                                                             : starts.size());
    std::vector<std::vector<double>> chosen;
    for (std::size_t s = 0; s < keep; ++s) chosen.push_back(candidates[s].second);
    starts = std::move(chosen);
    screening = {{"draws", sampling.screen_draws}, {"parameters", sampling.screen_parameters},
                 {"starts_from_draws", from_draws}, {"best_log_likelihood", candidates[0].first}};
  }
  std::vector<double> best;
  double best_log_likelihood = -std::numeric_limits<double>::infinity();
  io::Json runs = io::Json::array();
  for (std::size_t s = 0; s < starts.size(); ++s) {
    const double start_log_likelihood = log_likelihood_on_search(starts[s]);
    const Polished polished = polish_maximum(search_on, starts[s], step, sampling.polish_calls, sampling.polish_method);
    calls += polished.calls + 1;
    runs.push_back({{"start_log_likelihood", std::isfinite(start_log_likelihood) ? io::Json(start_log_likelihood) : io::Json()},
                    {"max_log_likelihood", std::isfinite(polished.log_likelihood) ? io::Json(polished.log_likelihood) : io::Json()},
                    {"calls", polished.calls},
                    {"converged", polished.converged},
                    {"restarts", polished.restarts},
                    {"start", named(names, starts[s])}});
    if (!options.quiet) {
      std::fprintf(stderr, "search %s: start %zu of %zu: max ln L %.3f after %ld calls\n", name.c_str(), s + 1,
                   starts.size(), polished.log_likelihood, static_cast<long>(polished.calls));
    }
    if (std::isfinite(polished.log_likelihood) && polished.log_likelihood > best_log_likelihood) {
      best_log_likelihood = polished.log_likelihood;
      best = polished.theta;
    }
  }
  if (best.empty()) {
    throw core::NumericalError("search " + name + ": the likelihood rejected every optimisation start");
  }
  io::Json surrogate_json = io::Json();
  if (surrogate) {
    std::int64_t real_calls = 1;
    const double at_surrogate_best = log_likelihood_or_rejected(evaluator, best);
    // The last polish starts from the better, on the search's own likelihood, of the
    // surrogate's best and the search's starts: where the surrogate's optimum lies far from
    // the own likelihood's (wide macro priors let it travel: p1/m5e9 eBPL + pixelised, the
    // surrogate's best 37125.3 on the nearest-cell likelihood against its start's 37136.7,
    // polished 37162.3 from the first and 37200.8 from the second), the result is then never
    // below its start.
    std::vector<double> polish_start = best;
    double polish_start_log_likelihood = at_surrogate_best;
    std::string polish_from = "surrogate";
    io::Json at_starts = io::Json::array();
    for (std::size_t s = 0; s < starts.size(); ++s) {
      const double value = log_likelihood_or_rejected(evaluator, starts[s]);
      ++real_calls;
      at_starts.push_back(std::isfinite(value) ? io::Json(value) : io::Json());
      if (std::isfinite(value) && !(value <= polish_start_log_likelihood)) {
        polish_start = starts[s];
        polish_start_log_likelihood = value;
        polish_from = "start " + std::to_string(s);
      }
    }
    Polished polished;
    polished.log_likelihood = -std::numeric_limits<double>::infinity();
    if (sampling.surrogate_polish_calls > 0) {
      polished = polish_maximum(evaluator, polish_start, step, sampling.surrogate_polish_calls, sampling.polish_method);
      real_calls += polished.calls;
    }
    surrogate_json = {{"source", sampling.surrogate_source},
                      {"max_log_likelihood", best_log_likelihood},
                      {"max_likelihood", named(names, best)},
                      {"calls", calls},
                      {"log_likelihood_at_its_maximum", std::isfinite(at_surrogate_best) ? io::Json(at_surrogate_best) : io::Json()},
                      {"log_likelihood_at_starts", at_starts},
                      {"polish_from", polish_from},
                      {"polish_calls", polished.calls},
                      {"polish_converged", polished.converged}};
    calls += real_calls;
    best_log_likelihood = polish_start_log_likelihood;
    best = polish_start;
    if (std::isfinite(polished.log_likelihood) && polished.log_likelihood > best_log_likelihood) {
      best_log_likelihood = polished.log_likelihood;
      best = polished.theta;
    }
    if (!std::isfinite(best_log_likelihood)) {
      throw core::NumericalError("search " + name + ": the likelihood rejected the surrogate's best point and its polish");
    }
    if (!options.quiet) {
      std::fprintf(stderr, "search %s: surrogate max ln L %.3f; on the search's likelihood %.3f, polished %.3f after %ld calls\n",
                   name.c_str(), surrogate_json["max_log_likelihood"].get<double>(), at_surrogate_best, best_log_likelihood,
                   static_cast<long>(polished.calls));
    }
  }
  io::Json result = io::make_document(kResultSchema, kResultVersion);
  result["search"] = name;
  result["dataset"] = {{"path", dataset.label}, {"sha256", dataset.sha256}};
  result["model"] = evaluator.model_json;
  result["likelihood"] = likelihood_settings.to_json();
  result["parameters"] = names;
  result["max_log_likelihood"] = best_log_likelihood;
  result["max_likelihood"] = named(names, best);
  result["posterior"] = io::Json::object();
  for (std::size_t p = 0; p < names.size(); ++p) result["posterior"][names[p]] = {{"max_likelihood", best[p]}};
  result["log_evidence"] = nullptr;
  result["log_evidence_error"] = nullptr;
  result["calls"] = calls;
  result["wall_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - clock_start).count();
  result["termination"] = "optimised";
  result["sampler"] = {{"requested_search", sampling.search},
                       {"requested_starts", sampling.starts},
                       {"requested_polish_calls", sampling.polish_calls},
                       {"requested_method", sampling.method},
                       {"requested_slices", sampling.slices},
                       {"live_points", 0},
                       {"seed", search_seed(options.seed, name)}};
  if (sampling.polish_method != "nelder_mead") result["sampler"]["requested_polish_method"] = sampling.polish_method;
  result["optimisation"] = {{"method", sampling.polish_method}, {"runs", runs}, {"screening", screening}};
  if (sampling.screen_draws > 0) {
    result["sampler"]["requested_screen_draws"] = sampling.screen_draws;
    result["sampler"]["requested_screen_parameters"] = sampling.screen_parameters;
  }
  if (!sampling.start_steps.empty()) result["sampler"]["requested_start_steps"] = sampling.start_steps;
  if (sampling.polish_starts > 0) result["sampler"]["requested_polish_starts"] = sampling.polish_starts;
  if (surrogate) {
    result["sampler"]["requested_surrogate_source"] = sampling.surrogate_source;
    result["sampler"]["requested_surrogate_polish_calls"] = sampling.surrogate_polish_calls;
    result["surrogate"] = surrogate_json;
  }
  write_best_fit(evaluator, best, name, dataset, options, directory, provenance, adapt_json, result);
  io::write_json(result_path.string(), result);
  return result;
}

io::Json run_search(const std::string& name, const io::Json& model_json, const SearchSampling& sampling,
                    const model::LikelihoodSettings& likelihood_settings, const DatasetRef& dataset,
                    const RunOptions& options, const std::string& directory,
                    const io::Provenance& provenance, const AdaptImage* adapt) {
  // The folder of the outputs and the checkpoint (grid-search --cell K writes DIR/cells/).
  fs::create_directories(directory);
  const io::Json adapt_json = adapt ? adapt->to_json() : io::Json();
  const fs::path result_path = fs::path(directory) / (name + ".json");
  const int live_points = std::max(options.min_live_points,
                                   static_cast<int>(std::lround(sampling.live_points * options.live_points_scale)));
  // A finished search with the same model, dataset, sampler settings and seed is reused: from
  // this folder, or copied (with its samples and images) from one of options.reuse_from (the
  // four chains of a dataset share their first, SIE search).
  auto reusable = [&](const fs::path& path) -> std::optional<io::Json> {
    if (!fs::exists(path)) return std::nullopt;
    if (options.reuse_requires_samples &&
        !fs::exists(path.parent_path() / (name + ".samples.fits")))
      return std::nullopt;
    const auto document = io::read_json(path.string());
    const io::Json& root = document.root;
    if (root.value("schema", "") == kResultSchema && root.contains("model") && root["model"] == model_json &&
        root.contains("dataset") && root["dataset"].value("sha256", "") == dataset.sha256 &&
        root.contains("likelihood") && root["likelihood"] == likelihood_settings.to_json() &&
        (sampling.search != "nested" || root["sampler"].value("live_points", 0) == live_points) &&
        root["sampler"].value("requested_method", std::string()) == sampling.method &&
        root["sampler"].value("requested_slices", -1) == sampling.slices &&
        root["sampler"].value("requested_slices_per_dimension", 0.0) == sampling.slices_per_dimension &&
        root["sampler"].value("requested_polish_calls", 0) == sampling.polish_calls &&
        root["sampler"].value("requested_clustering", false) == sampling.clustering &&
        root["sampler"].value("requested_ensemble_steps", 0) == sampling.ensemble_steps &&
        root["sampler"].value("requested_polish_method", std::string("nelder_mead")) == sampling.polish_method &&
        root["sampler"].value("requested_search", std::string("nested")) == sampling.search &&
        (sampling.search == "nested" || (root["sampler"].value("requested_starts", io::Json()) == sampling.starts &&
                                         root["sampler"].value("requested_screen_draws", 0) == sampling.screen_draws &&
                                         root["sampler"].value("requested_screen_parameters", io::Json::array()) ==
                                             (sampling.screen_draws > 0 ? sampling.screen_parameters : io::Json::array()) &&
                                         root["sampler"].value("requested_start_steps", io::Json::object()) ==
                                             (sampling.start_steps.empty() ? io::Json::object() : sampling.start_steps) &&
                                         root["sampler"].value("requested_polish_starts", 0) == sampling.polish_starts &&
                                         root["sampler"].value("requested_surrogate_source", io::Json::object()) ==
                                             sampling.surrogate_source &&
                                         root["sampler"].value("requested_surrogate_polish_calls", 0) ==
                                             (sampling.surrogate_source.empty() ? 0 : sampling.surrogate_polish_calls))) &&
        root["sampler"].value("seed", std::uint64_t{0}) == search_seed(options.seed, name) &&
        same_adapt_image(root.contains("adapt_image") ? root["adapt_image"] : io::Json(), adapt_json)) {
      return root;
    }
    return std::nullopt;
  };
  if (options.reuse_finished) {
    if (auto found = reusable(result_path)) {
      restore_missing_fit(name, *found, model_json, likelihood_settings, dataset, options, directory, adapt, adapt_json);
      // The reused result is current for these inputs, so it is dated now: a make rule whose
      // prerequisite was touched without a change that matters (a settings file checked out
      // again) then sees its target up to date, instead of rerunning it, and everything after
      // it, on every invocation.
      std::error_code ignored;
      fs::last_write_time(result_path, fs::file_time_type::clock::now(), ignored);
      return *found;
    }
    for (const auto& other : options.reuse_from) {
      const fs::path other_path = fs::path(other) / (name + ".json");
      if (!fs::exists(other) || fs::equivalent(fs::path(other), fs::path(directory))) continue;
      auto found = reusable(other_path);
      if (!found) continue;
      for (const std::string suffix : {".samples.fits", ".fit.fits", ".json"}) {
        const fs::path from = fs::path(other) / (name + suffix), to = fs::path(directory) / (name + suffix);
        if (!fs::exists(from)) continue;
        // Copy under a temporary name, then rename: never a partial file under the real name.
        const fs::path temporary = to.string() + ".copy.tmp";
        fs::copy_file(from, temporary, fs::copy_options::overwrite_existing);
        fs::rename(temporary, to);
      }
      if (!options.quiet) std::cerr << name << ": reused the finished search in " << other << "\n";
      restore_missing_fit(name, *found, model_json, likelihood_settings, dataset, options, directory, adapt, adapt_json);
      return *found;
    }
  }

  const std::unique_ptr<SearchEvaluator> evaluator =
      make_evaluator(name, model_json, likelihood_settings, dataset, directory, adapt);
  const model::ModelParameterisation& model = evaluator->model;
  const std::unique_ptr<model::PixelisedLikelihood>& pixelised = evaluator->pixelised;
  const std::vector<sampler::Prior>& priors = evaluator->priors;

  sampler::Settings settings;
  settings.live_points = live_points;
  settings.dlogz = sampling.dlogz;
  settings.max_calls = sampling.max_calls;
  settings.slices = sampling.slices;
  settings.slices_per_dimension = sampling.slices_per_dimension;
  settings.clustering = sampling.clustering;
  settings.ensemble.steps = sampling.ensemble_steps;
  settings.method = sampler::parse_method(sampling.method);
  settings.threads = options.threads;
  settings.seed = search_seed(options.seed, name);
  settings.quiet = options.quiet;
  settings.label = name;
  // A constrained search keeps its checkpoint apart: the sampler's fingerprint holds the priors
  // and sampling, not the likelihood, and a run with a positions threshold must not resume live
  // points drawn without it (or with other positions).
  const std::string constraint =
      likelihood_settings.positions.enabled()
          ? ".positions-" + io::sha256_of_bytes(likelihood_settings.positions.to_json().dump()).substr(0, 12)
          : std::string();
  settings.checkpoint_path = (fs::path(directory) / (name + constraint + ".checkpoint")).string();
  settings.checkpoint_seconds = options.checkpoint_seconds;
  settings.replace_stale_checkpoint = true;  // this search reruns because its inputs changed

  if (sampling.search == "optimise") {
    std::unique_ptr<SearchEvaluator> surrogate;
    if (!sampling.surrogate_source.empty()) {
      if (source_type_of(model_json) != "pixelised") {
        throw core::InputError(core::Location{directory + "/" + name, "model.source.type"},
                               "a surrogate likelihood (--surrogate-interpolation) needs a pixelised source");
      }
      surrogate = make_evaluator(name, with_source_keys(model_json, sampling.surrogate_source), likelihood_settings,
                                 dataset, directory, adapt);
    }
    return optimise_search(name, *evaluator, sampling, likelihood_settings, dataset, options, directory, provenance,
                           adapt_json, result_path, surrogate.get());
  }
  auto log_likelihood_of = [&](const std::vector<double>& theta) { return (*evaluator)(theta); };
  // The rejection counts go into the checkpoint, so a resumed search reports the whole run's.
  settings.counters = [&]() -> std::vector<std::int64_t> {
    const std::int64_t inversion = pixelised ? pixelised->rejections().count : 0;
    const std::int64_t positions = !evaluator->positions_enabled ? 0
                                   : pixelised                   ? pixelised->positions_rejections()
                                                                 : evaluator->parametric->positions_rejections();
    return {inversion, positions};
  };
  const sampler::Result run = sampler::run_nested(priors, log_likelihood_of, settings);

  // Optional polish of the best point (ΔL is a difference of maxima): Nelder-Mead in the unit
  // cube of the free parameters from the sampler's best, steps of twice the spread of the last
  // K samples (the final live points).
  std::vector<double> best = run.max_likelihood;
  double best_log_likelihood = run.max_log_likelihood;
  io::Json polish = io::Json();
  if (sampling.polish_calls > 0) {
    const std::size_t tail = std::min<std::size_t>(run.samples.size(), static_cast<std::size_t>(live_points));
    std::vector<double> step(priors.size(), 0.0);
    for (std::size_t i = 0; i < priors.size(); ++i) {
      if (priors[i].is_fixed()) continue;
      double sum = 0, sum2 = 0;
      for (std::size_t k = run.samples.size() - tail; k < run.samples.size(); ++k) {
        const double u = priors[i].to_unit(run.samples[k][i]);
        sum += u, sum2 += u * u;
      }
      const double mean = sum / tail, sd = std::sqrt(std::max(0.0, sum2 / tail - mean * mean));
      step[i] = std::clamp(2.0 * sd, 1e-7, 0.1);
    }
    const Polished polished = polish_maximum(*evaluator, best, step, sampling.polish_calls, sampling.polish_method);
    const double sampler_best = best_log_likelihood;
    if (std::isfinite(polished.log_likelihood) && polished.log_likelihood > best_log_likelihood) {
      best = polished.theta;
      best_log_likelihood = polished.log_likelihood;
    }
    polish = {{"calls", polished.calls}, {"converged", polished.converged},
              {"restarts", polished.restarts},
              {"sampler_max_log_likelihood", sampler_best}, {"max_log_likelihood", best_log_likelihood},
              {"improvement", best_log_likelihood - sampler_best}};
    if (sampling.polish_method != "nelder_mead") polish["method"] = sampling.polish_method;
  }

  const std::vector<std::string> names = pixelised ? pixelised->names(model) : model.names();
  io::Json result = io::make_document(kResultSchema, kResultVersion);
  result["search"] = name;
  result["dataset"] = {{"path", dataset.label}, {"sha256", dataset.sha256}};
  result["model"] = model_json;
  result["likelihood"] = likelihood_settings.to_json();
  result["parameters"] = names;
  const io::Json summary = run.summary_json(names);
  for (auto it = summary.begin(); it != summary.end(); ++it) result[it.key()] = it.value();
  result["sampler"]["requested_method"] = sampling.method;
  result["sampler"]["requested_slices"] = sampling.slices;
  if (sampling.slices_per_dimension > 0.0) {
    result["sampler"]["requested_slices_per_dimension"] = sampling.slices_per_dimension;
  }
  result["sampler"]["requested_polish_calls"] = sampling.polish_calls;
  if (sampling.clustering) result["sampler"]["requested_clustering"] = true;
  if (sampling.ensemble_steps > 0) result["sampler"]["requested_ensemble_steps"] = sampling.ensemble_steps;
  // Written only when not the default, so results made before the choice existed are reused.
  if (sampling.polish_method != "nelder_mead") result["sampler"]["requested_polish_method"] = sampling.polish_method;
  if (!polish.is_null()) {
    result["polish"] = polish;
    result["max_likelihood"] = named(names, best);  // name -> value, as the sampler's summary
  }
  // Each posterior entry also carries the maximum-likelihood value (prior passing's "fix").
  for (std::size_t p = 0; p < names.size(); ++p) result["posterior"][names[p]]["max_likelihood"] = best[p];
  result["log_evidence"] = run.log_z;
  result["log_evidence_error"] = run.log_z_err;
  result["max_log_likelihood"] = best_log_likelihood;
  write_best_fit(*evaluator, best, name, dataset, options, directory, provenance, adapt_json, result);
  // A resumed search's counts so far are this session's; add those before the resume.
  const std::vector<std::int64_t>& before = run.counters_before_resume;
  if (before.size() >= 2) {
    if (result.contains("inversion_rejections")) {
      result["inversion_rejections"]["count"] = result["inversion_rejections"]["count"].get<std::int64_t>() + before[0];
      if (before[0] > 0 && result["inversion_rejections"].contains("first"))
        result["inversion_rejections"]["first"]["after_resume"] = true;
    }
    if (result.contains("positions_rejections"))
      result["positions_rejections"] = result["positions_rejections"].get<std::int64_t>() + before[1];
  }
  if (run.counters_partial && (result.contains("inversion_rejections") || result.contains("positions_rejections")))
    result["rejection_counts_partial"] = true;  // resumed from a checkpoint that predates them
  run.write_samples_fits((fs::path(directory) / (name + ".samples.fits")).string(), provenance, names);
  io::write_json(result_path.string(), result);
  std::error_code ignored;
  fs::remove(settings.checkpoint_path, ignored);
  return result;
}

PositionsOfFit positions_threshold_of(const std::string& label, const io::Json& model_json, const io::Json& point,
                                      const model::LikelihoodSettings& likelihood, const DatasetRef& dataset,
                                      const AdaptImage* adapt, const PositionsSettings& settings) {
  model::LikelihoodSettings unconstrained = likelihood;
  unconstrained.positions = {};
  const std::unique_ptr<SearchEvaluator> evaluator = make_evaluator(label, model_json, unconstrained, dataset, "", adapt);
  const model::ModelParameterisation& model = evaluator->model;
  const std::vector<double> theta = theta_by_names(evaluator->names(), point, {label, ""});
  std::vector<profiles::ProfileSpec> mass;
  std::string reason;
  if (!model.mass_instance(theta.data(), mass, &reason)) throw core::DataError(core::Location{label, "max_likelihood"}, reason);

  double source_x = 0, source_y = 0;
  std::string source_point;
  if (evaluator->pixelised) {
    const model::PixelisedFit fit = evaluator->pixelised->fit(model, theta.data());
    const auto& values = fit.inversion.source_values;
    if (values.empty()) throw core::DataError(core::Location{label, "source"}, "the inversion has no source pixels");
    const std::size_t brightest =
        static_cast<std::size_t>(std::max_element(values.begin(), values.end()) - values.begin());
    source_x = fit.inversion.source_centres.x[brightest];
    source_y = fit.inversion.source_centres.y[brightest];
    source_point = "the brightest reconstructed source pixel";
  } else {
    std::vector<profiles::ProfileSpec> source;
    if (!model.source_instance(theta.data(), source) || source.empty() || !source.front().values.count("centre_x")) {
      throw core::DataError(core::Location{label, "source"}, "the model has no source profile with a centre");
    }
    source_x = source.front().values.at("centre_x");
    source_y = source.front().values.at("centre_y");
    source_point = "the first source profile's centre";
  }

  const lensing::LensModel lens(context_of(model), mass, {});
  const lensing::DeflectionFunction deflections = [&lens](const double* x, const double* y, std::size_t n,
                                                          double* ax, double* ay) {
    lensing::deflections(lens, x, y, n, ax, ay);
  };
  lensing::ImagePositionSettings solver;
  solver.half_extent = likelihood.mask_radius;
  solver.spacing = settings.solver_spacing;
  std::vector<lensing::ImagePosition> images;
  for (const auto& image : lensing::image_positions(deflections, source_x, source_y, solver)) {
    if (std::hypot(image.x, image.y) <= likelihood.mask_radius) images.push_back(image);
  }
  if (images.size() < 2) {
    throw core::DataError(core::Location{label, "source"}, "the source's brightest point is not multiply imaged "
                          "inside the mask, so it sets no positions threshold",
                          std::to_string(images.size()) + " image(s) of (" + core::to_string_exact(source_x) + ", " +
                              core::to_string_exact(source_y) + ")",
                          "two or more (refine --positions none fits without the threshold)");
  }
  PositionsOfFit out;
  io::Json listed = io::Json::array();
  // Rounded to 1e-6": far below any image's precision, and a search's reuse key (its likelihood
  // settings) then does not hang on the last bits of a Newton solution.
  const auto rounded = [](double v) { return std::round(v * 1e6) / 1e6; };
  for (const auto& image : images) {
    out.positions.x.push_back(rounded(image.x));
    out.positions.y.push_back(rounded(image.y));
    listed.push_back({{"x", out.positions.x.back()}, {"y", out.positions.y.back()}, {"magnification", image.magnification}});
  }
  out.positions.threshold = 1.0;  // any, to measure the fit's own separation
  const model::PositionsCheck check(out.positions);
  profiles::ProfileContext context = context_of(model);
  const double separation = check.max_separation(context, mass);
  out.positions.threshold = rounded(std::max(settings.factor * separation, settings.minimum_threshold));
  out.record = {{"from", label},
                {"source_point", {{"x", source_x}, {"y", source_y}, {"what", source_point}}},
                {"images", listed},
                {"max_separation_at_fit", separation},
                {"factor", settings.factor},
                {"minimum_threshold", settings.minimum_threshold},
                {"threshold", out.positions.threshold}};
  return out;
}

io::Json max_likelihood_by_name(const io::Json& result) {
  const io::Json& ml = result.at("max_likelihood");
  if (ml.is_object()) return ml;
  io::Json out = io::Json::object();
  const io::Json& names = result.at("parameters");
  for (std::size_t p = 0; p < names.size() && p < ml.size(); ++p) out[names[p].get<std::string>()] = ml[p];
  return out;
}

std::vector<double> log_likelihoods_at(const std::string& label, const io::Json& model_json,
                                       const std::vector<io::Json>& points,
                                       const model::LikelihoodSettings& likelihood, const DatasetRef& dataset,
                                       const AdaptImage* adapt) {
  // One evaluator for every point: a pixelised one builds its inversion problem and mesh
  // settings once, not once a point.
  const std::unique_ptr<SearchEvaluator> evaluator = make_evaluator(label, model_json, likelihood, dataset, "", adapt);
  const std::vector<std::string> names = evaluator->names();
  std::vector<double> out;
  out.reserve(points.size());
  for (std::size_t k = 0; k < points.size(); ++k) {
    const std::vector<double> theta = theta_by_names(names, points[k], {label, "points[" + std::to_string(k) + "]."});
    out.push_back(log_likelihood_or_rejected(*evaluator, theta));
  }
  return out;
}

io::Json polish_from(const std::string& label, const io::Json& model_json, const io::Json& by_name,
                     const io::Json& posterior, std::int64_t calls, const model::LikelihoodSettings& likelihood,
                     const DatasetRef& dataset, const AdaptImage* adapt, const std::string& method,
                     const io::Json& unit_steps) {
  const std::unique_ptr<SearchEvaluator> evaluator = make_evaluator(label, model_json, likelihood, dataset, "", adapt);
  const std::vector<std::string> names = evaluator->names();
  const std::vector<double> theta = theta_by_names(names, by_name, {label, ""});
  std::vector<double> step(names.size(), 0.01);
  for (std::size_t p = 0; p < names.size(); ++p) {
    step[p] = posterior_unit_step(evaluator->priors[p], names[p], theta[p], posterior, step[p]);
    if (unit_steps.is_object() && unit_steps.contains(names[p])) step[p] = unit_steps[names[p]].get<double>();
  }
  const double start_log_likelihood = log_likelihood_or_rejected(*evaluator, theta);
  const Polished polished = polish_maximum(*evaluator, theta, step, calls, method);
  const bool improved = std::isfinite(polished.log_likelihood) && !(polished.log_likelihood < start_log_likelihood);
  return {{"start_log_likelihood", start_log_likelihood},
          {"max_log_likelihood", improved ? polished.log_likelihood : start_log_likelihood},
          {"max_likelihood", named(names, improved ? polished.theta : theta)},
          {"calls", polished.calls + 1},
          {"converged", polished.converged},
          {"restarts", polished.restarts}};
}

void require_fit_mask(const DatasetRef& dataset, const model::LikelihoodSettings& settings,
                      const core::Location& radius) {
  try {
    model::fit_mask(*dataset.dataset, settings);
  } catch (const core::DataError&) {
    const imaging::Dataset& data = *dataset.dataset;
    if (!imaging::circular_mask(data.ny(), data.nx(), data.pixel_scale, settings.mask_radius).any()) {
      throw core::DataError(radius, "the mask leaves no pixel of " + dataset.label,
                            core::to_string_exact(settings.mask_radius) + "\"",
                            "a radius that covers at least one pixel centre");
    }
    throw core::DataError(core::Location{dataset.label, "MASK"},
                          "the dataset's MASK shares no pixel with the circle of " + radius.str(),
                          core::to_string_exact(settings.mask_radius) + "\"", "a MASK that uses pixels inside it");
  }
}

void check_pipeline_inputs(const Pipeline& pipeline, const DatasetRef& dataset, const io::JsonNode* stellar,
                           const RunOptions& options) {
  if (!options.stop_after.empty() &&
      std::none_of(pipeline.searches.begin(), pipeline.searches.end(),
                   [&](const SearchSpec& s) { return s.name == options.stop_after; })) {
    std::string names;
    for (const auto& s : pipeline.searches) names += (names.empty() ? "" : ", ") + s.name;
    throw core::InputError(core::Location{pipeline.file, "searches"}, "no search to stop after",
                           "\"" + options.stop_after + "\"", "one of " + names);
  }
  for (const auto& search : pipeline.searches) {
    const model::LikelihoodSettings settings = likelihood_settings(pipeline, search);
    const bool own = search.likelihood.is_object() && search.likelihood.contains("mask_radius");
    require_fit_mask(dataset, settings,
                     core::Location{pipeline.file, (own ? "searches." + search.name + "." : std::string()) +
                                                       "likelihood.mask_radius"});
    io::Json model = search.model;
    if (has_stellar_placeholder(model)) {
      if (!stellar) {
        throw core::InputError(core::Location{pipeline.file, "searches." + search.name},
                               "the model needs the stellar light fit", {}, "--stellar LIGHT.json (fit-light output)");
      }
      model = expand_stellar(model, *stellar);
    }
    // Its profiles and priors, read as the search will read them (prior passing changes
    // priors, not names; a source taken from an earlier search is that search's, read there).
    if (!search.source_from.empty()) model.erase("source");
    const auto parsed =
        model::ModelParameterisation::from_json(io::JsonNode(model, pipeline.file, "searches." + search.name + ".model"));
    for (const auto& parameter : parsed.free_parameters())
      sampler::parse_prior(io::JsonNode(parameter.prior, parameter.where.file, parameter.where.item));
    if (search.name == options.stop_after) break;  // later searches do not run
  }
  if (!options.external_priors.empty()) {
    io::require_schema(io::read_json(options.external_priors), kResultSchema, kResultVersion);
  }
}

io::Json run_pipeline(const Pipeline& pipeline, const DatasetRef& dataset, const io::JsonNode* stellar,
                      const RunOptions& options, const std::string& directory,
                      const io::Provenance& provenance) {
  std::map<std::string, io::Json> finished;
  io::Json last;
  check_pipeline_inputs(pipeline, dataset, stellar, options);
  for (const auto& search : pipeline.searches) {
    io::Json model = search.model;
    if (has_stellar_placeholder(model)) model = expand_stellar(model, *stellar);
    if (!search.priors_from.empty()) {
      const io::Json& previous = finished.at(search.priors_from);
      const auto estimates = posterior_estimates(io::JsonNode(previous, directory + "/" + search.priors_from + ".json"));
      model = pass_priors(model, estimates, pipeline.prior_passing, search.fix, search.fresh);
    }
    if (!search.external_priors.empty() && !options.external_priors.empty()) {
      const auto document = io::read_json(options.external_priors);
      auto estimates = posterior_estimates(io::JsonNode(document));
      std::erase_if(estimates, [&](const auto& entry) { return !core::glob_match_any(search.external_priors, entry.first); });
      if (estimates.empty()) {
        throw core::DataError(core::Location{options.external_priors, "posterior"},
                              "no parameter of search " + search.name + "'s external_priors in this result");
      }
      model = pass_priors(model, estimates, pipeline.prior_passing, {}, search.fresh);
    }
    if (!search.source_from.empty()) {
      model["source"] = finished.at(search.source_from).at("max_likelihood_model").at("source");
    }
    for (const auto& [key, value] : search.source_overrides.items()) model["source"][key] = value;
    std::optional<AdaptImage> adapt;
    if (!search.adapt_image_from.empty()) adapt = read_adapt_image(search.adapt_image_from, directory);
    if (!model.contains("redshifts")) {
      model["redshifts"] = {{"lens", dataset.dataset->z_lens}, {"source", dataset.dataset->z_source}};
    }
    SearchSampling sampling = search.sampling;
    if (sampling.search == "optimise") {
      // An optimised search of a chain (a mass refit of the pixelised source stage, paper §3.2
      // searches [2] and [4]): BOBYQA or Nelder-Mead from the maximum of the search it takes
      // its priors from, first steps twice that search's posterior sd.
      const io::Json& previous = finished.at(search.priors_from);
      sampling.starts = io::Json::array({max_likelihood_by_name(previous)});
      if (search.start_step > 0) {
        // One unit-cube first step for every parameter: the previous posterior's sd can be far
        // smaller than the distance to this search's maximum (a pixelised source after a
        // parametric one: 70 sd in e1 on p1/smooth), and BOBYQA's trust region then shrinks
        // on the nearest-cell mesh's jumps before it gets there.
        sampling.start_steps = io::Json::object();
        for (const auto& [key, value] : sampling.starts[0].items()) sampling.start_steps[key] = search.start_step;
      } else {
        sampling.start_posterior = previous.value("posterior", io::Json::object());
      }
    }
    last = run_search(search.name, model, sampling, likelihood_settings(pipeline, search), dataset, options,
                      directory, provenance, adapt ? &*adapt : nullptr);
    if (sampling.search == "optimise") {
      // No posterior was sampled: the widths passed on are the previous search's, re-centred on
      // this search's maximum (so the next search's priors are max(3 sd, floor) wide about it,
      // as if this search had measured the same sd). Rewritten in place; idempotent on reuse.
      const std::string previous_file = directory + "/" + search.priors_from + ".json";
      const auto widths = posterior_estimates(io::JsonNode(finished.at(search.priors_from), previous_file));
      for (auto& [name, entry] : last["posterior"].items()) {
        const auto found = widths.find(name);
        if (found == widths.end()) {
          throw core::DataError(core::Location{previous_file, "posterior." + name},
                                "an optimised search's parameter has no posterior width in the search it starts from");
        }
        const double best = entry.at("max_likelihood").get<double>();
        entry = {{"max_likelihood", best}, {"median", best}, {"sd_carried", found->second.sigma},
                 {"sd_carried_from", search.priors_from}};
      }
      io::write_json((fs::path(directory) / (search.name + ".json")).string(), last);
    }
    finished[search.name] = last;
    if (search.name == options.stop_after) return last;
  }
  io::Json smooth = last;
  // A last search that fits only the source (every free parameter source.*, the mass fixed):
  // smooth.json is the mass search it took its priors from, with this refit's source.
  const SearchSpec& final_search = pipeline.searches.back();
  bool source_only = !final_search.priors_from.empty();
  for (const auto& parameter : last.at("parameters")) {
    if (parameter.get<std::string>().rfind("source.", 0) != 0) source_only = false;
  }
  if (source_only) {
    smooth = finished.at(final_search.priors_from);
    smooth["model"]["source"] = last["max_likelihood_model"]["source"];
    smooth["max_likelihood_model"]["source"] = last["max_likelihood_model"]["source"];
    smooth.erase("adapt_image");
    if (last.contains("adapt_image")) smooth["adapt_image"] = last["adapt_image"];
    smooth["source_refit"] = {{"search", final_search.name},
                              {"log_evidence", last["log_evidence"]},
                              {"max_log_likelihood", last["max_log_likelihood"]},
                              {"max_likelihood_source", last["max_likelihood_model"]["source"]},
                              {"fit", last["fit"]}};
  }
  smooth["pipeline"] = {{"file", pipeline.file}, {"description", pipeline.description}};
  smooth["prior_passing"] = pipeline.prior_passing_json;
  io::Json chain = io::Json::array();
  for (const auto& search : pipeline.searches) {
    const io::Json& r = finished[search.name];
    chain.push_back({{"search", search.name},
                     {"log_evidence", r.contains("log_evidence") ? r["log_evidence"] : io::Json()},
                     {"max_log_likelihood", r.value("max_log_likelihood", 0.0)},
                     {"calls", r.value("calls", 0)},
                     {"wall_s", r.value("wall_s", 0.0)}});
  }
  smooth["chain"] = chain;
  io::write_json((fs::path(directory) / "smooth.json").string(), smooth);
  return smooth;
}

}  // namespace sublens::pipeline
