#include "pipeline/search.hpp"

#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>

#include "core/error.hpp"
#include "io/atomic_output.hpp"
#include "io/fits.hpp"
#include "model/pixelised_likelihood.hpp"
#include "sampler/nested.hpp"
#include "sampler/prior.hpp"

namespace sublens::pipeline {

namespace fs = std::filesystem;

namespace {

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

}  // namespace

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

io::Json run_search(const std::string& name, const io::Json& model_json, const SearchSampling& sampling,
                    const model::LikelihoodSettings& likelihood_settings, const DatasetRef& dataset,
                    const RunOptions& options, const std::string& directory,
                    const io::Provenance& provenance) {
  // The folder of the outputs and the checkpoint (grid-search --cell K writes DIR/cells/).
  fs::create_directories(directory);
  const fs::path result_path = fs::path(directory) / (name + ".json");
  const int live_points = std::max(options.min_live_points,
                                   static_cast<int>(std::lround(sampling.live_points * options.live_points_scale)));
  // A finished search with the same model, dataset, sampler settings and seed is reused.
  if (options.reuse_finished && fs::exists(result_path)) {
    const auto document = io::read_json(result_path.string());
    const io::Json& root = document.root;
    if (root.value("schema", "") == kResultSchema && root.contains("model") && root["model"] == model_json &&
        root.contains("dataset") && root["dataset"].value("sha256", "") == dataset.sha256 &&
        root["sampler"].value("live_points", 0) == live_points &&
        root["sampler"].value("requested_method", std::string()) == sampling.method &&
        root["sampler"].value("requested_slices", -1) == sampling.slices &&
        root["sampler"].value("seed", std::uint64_t{0}) == search_seed(options.seed, name)) {
      return root;
    }
  }

  const model::ModelParameterisation model =
      model::ModelParameterisation::from_json(io::JsonNode(model_json, directory + "/" + name, "model"));
  // A pixelised source (model "source": {"type": "pixelised", ...}) is fitted by the evidence
  // of a source inversion, whose regularisation priors follow the model's free parameters.
  std::unique_ptr<model::PixelisedLikelihood> pixelised;
  std::unique_ptr<model::ImagingLikelihood> parametric;
  if (model::PixelisedSourceSpec::is_pixelised(model.source_json())) {
    pixelised = std::make_unique<model::PixelisedLikelihood>(*dataset.dataset, model, likelihood_settings);
  } else {
    parametric = std::make_unique<model::ImagingLikelihood>(*dataset.dataset, likelihood_settings);
  }
  const std::vector<model::FreeParameter> free_parameters =
      pixelised ? pixelised->free_parameters(model) : model.free_parameters();
  std::vector<sampler::Prior> priors;
  for (const auto& parameter : free_parameters) {
    priors.push_back(sampler::parse_prior(io::JsonNode(parameter.prior, parameter.where.file, parameter.where.item)));
  }
  if (priors.empty()) {
    throw core::DataError(core::Location{directory + "/" + name, "model"}, "the search has no free parameters");
  }

  sampler::Settings settings;
  settings.live_points = live_points;
  settings.dlogz = sampling.dlogz;
  settings.max_calls = sampling.max_calls;
  settings.slices = sampling.slices;
  settings.method = sampler::parse_method(sampling.method);
  settings.threads = options.threads;
  settings.seed = search_seed(options.seed, name);
  settings.quiet = options.quiet;
  settings.label = name;
  settings.checkpoint_path = (fs::path(directory) / (name + ".checkpoint")).string();
  settings.checkpoint_seconds = options.checkpoint_seconds;

  const sampler::Result run = sampler::run_nested(
      priors, [&](const std::vector<double>& theta) {
        return pixelised ? pixelised->log_likelihood(model, theta.data())
                         : parametric->log_likelihood(model, theta.data());
      },
      settings);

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
  // Each posterior entry also carries the maximum-likelihood value (prior passing's "fix").
  for (std::size_t p = 0; p < names.size(); ++p) result["posterior"][names[p]]["max_likelihood"] = run.max_likelihood[p];
  result["log_evidence"] = run.log_z;
  result["log_evidence_error"] = run.log_z_err;
  result["max_log_likelihood"] = run.max_log_likelihood;
  const io::Json best_model = model.instance_json(run.max_likelihood.data());
  result["max_likelihood_model"] = best_model;

  // The best fit's images and chi^2.
  model::FitImages images;
  if (pixelised) {
    images = pixelised->images(model, run.max_likelihood.data());
  } else {
    std::vector<profiles::ProfileSpec> mass, source;
    model.mass_instance(run.max_likelihood.data(), mass);
    model.source_instance(run.max_likelihood.data(), source);
    images = parametric->images(context_of(model), mass, source);
  }
  result["fit"] = {{"chi_squared", images.chi_squared},
                   {"pixels", images.pixels},
                   {"chi_squared_per_pixel", images.chi_squared / static_cast<double>(images.pixels)},
                   {"log_likelihood", images.log_likelihood}};
  result["provenance"] = provenance.to_json();

  fs::create_directories(directory);
  run.write_samples_fits((fs::path(directory) / (name + ".samples.fits")).string(), provenance, names);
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
  io::write_json(result_path.string(), result);
  std::error_code ignored;
  fs::remove(settings.checkpoint_path, ignored);
  return result;
}

io::Json run_pipeline(const Pipeline& pipeline, const DatasetRef& dataset, const io::JsonNode* stellar,
                      const RunOptions& options, const std::string& directory,
                      const io::Provenance& provenance) {
  std::map<std::string, io::Json> finished;
  io::Json last;
  for (const auto& search : pipeline.searches) {
    io::Json model = search.model;
    if (has_stellar_placeholder(model)) {
      if (!stellar) {
        throw core::InputError(core::Location{pipeline.file, "searches." + search.name},
                               "the model needs the stellar light fit", {}, "--stellar LIGHT.json (fit-light output)");
      }
      model = expand_stellar(model, *stellar);
    }
    if (!search.priors_from.empty()) {
      const io::Json& previous = finished.at(search.priors_from);
      const auto estimates = posterior_estimates(io::JsonNode(previous, directory + "/" + search.priors_from + ".json"));
      model = pass_priors(model, estimates, pipeline.prior_passing, search.fix, search.fresh);
    }
    if (!model.contains("redshifts")) {
      model["redshifts"] = {{"lens", dataset.dataset->z_lens}, {"source", dataset.dataset->z_source}};
    }
    last = run_search(search.name, model, search.sampling, likelihood_settings(pipeline, search), dataset, options,
                      directory, provenance);
    finished[search.name] = last;
  }
  io::Json smooth = last;
  smooth["pipeline"] = {{"file", pipeline.file}, {"description", pipeline.description}};
  smooth["prior_passing"] = pipeline.prior_passing_json;
  io::Json chain = io::Json::array();
  for (const auto& search : pipeline.searches) {
    const io::Json& r = finished[search.name];
    chain.push_back({{"search", search.name},
                     {"log_evidence", r.value("log_evidence", 0.0)},
                     {"max_log_likelihood", r.value("max_log_likelihood", 0.0)},
                     {"calls", r.value("calls", 0)},
                     {"wall_s", r.value("wall_s", 0.0)}});
  }
  smooth["chain"] = chain;
  io::write_json((fs::path(directory) / "smooth.json").string(), smooth);
  return smooth;
}

}  // namespace sublens::pipeline
