#include "pipeline/pipeline.hpp"

#include "sampler/nested.hpp"

#include "core/error.hpp"

namespace sublens::pipeline {

using core::DataError;

namespace {
std::vector<std::string> strings(const io::JsonNode& node) {
  std::vector<std::string> list;
  for (std::size_t i = 0; i < node.size(); ++i) list.push_back(node.at(i).string());
  return list;
}
}  // namespace

Pipeline Pipeline::read(const std::string& path) { return from_json(io::read_json(path)); }

Pipeline Pipeline::from_json(const io::JsonDocument& document) {
  io::require_schema(document, "sublens/pipeline", 1);
  const io::JsonNode root(document);
  root.reject_unknown_keys({"schema", "version", "description", "likelihood", "prior_passing",
                            "searches", "provenance"});
  Pipeline pipeline;
  pipeline.file = document.file;
  pipeline.description = root.string_or("description", "");
  pipeline.likelihood = root.has("likelihood") ? root.at("likelihood").raw() : io::Json::object();
  if (root.has("prior_passing")) {
    pipeline.prior_passing = PriorPassingSettings::from_json(root.at("prior_passing"));
    pipeline.prior_passing_json = root.at("prior_passing").raw();
  }
  const io::JsonNode searches = root.at("searches");
  if (searches.size() == 0) throw DataError(searches.where(), "a pipeline needs at least one search");
  for (std::size_t i = 0; i < searches.size(); ++i) {
    const io::JsonNode node = searches.at(i);
    node.reject_unknown_keys({"name", "model", "priors_from", "fix", "fresh", "sampler", "likelihood",
                              "description", "source_from", "adapt_image_from", "source_overrides", "external_priors"});
    SearchSpec search;
    search.name = node.at("name").string();
    if (pipeline.find(search.name)) {
      throw DataError(node.at("name").where(), "two searches share a name", search.name);
    }
    search.model = node.at("model").raw();
    if (node.has("priors_from")) {
      search.priors_from = node.at("priors_from").string();
      if (!pipeline.find(search.priors_from)) {
        throw DataError(node.at("priors_from").where(), "priors come from an unknown or later search",
                        "\"" + search.priors_from + "\"", "the name of an earlier search");
      }
    }
    for (const auto& [key, target] : {std::pair<const char*, std::string*>{"source_from", &search.source_from},
                                      std::pair<const char*, std::string*>{"adapt_image_from", &search.adapt_image_from}}) {
      if (!node.has(key)) continue;
      *target = node.at(key).string();
      if (!pipeline.find(*target)) {
        throw DataError(node.at(key).where(), std::string(key) + " names an unknown or later search",
                        "\"" + *target + "\"", "the name of an earlier search");
      }
    }
    if (node.has("source_overrides")) {
      search.source_overrides = node.at("source_overrides").raw();
      if (!search.source_overrides.is_object()) {
        throw DataError(node.at("source_overrides").where(), "source overrides must be an object of source keys");
      }
    }
    if (node.has("fix")) search.fix = strings(node.at("fix"));
    if (node.has("fresh")) search.fresh = strings(node.at("fresh"));
    if (node.has("external_priors")) search.external_priors = strings(node.at("external_priors"));
    if (node.has("sampler")) {
      const io::JsonNode sampler = node.at("sampler");
      sampler.reject_unknown_keys({"live_points", "dlogz", "max_calls", "slices", "slices_per_dimension", "method", "polish_calls", "ensemble_steps",
                                  "clustering", "search", "polish_method", "start_step", "screen_draws",
                                  "screen_parameters", "polish_starts"});
      if (sampler.has("live_points")) search.sampling.live_points = static_cast<int>(sampler.at("live_points").integer());
      search.sampling.dlogz = sampler.number_or("dlogz", search.sampling.dlogz);
      if (sampler.has("max_calls")) search.sampling.max_calls = static_cast<int>(sampler.at("max_calls").integer());
      if (sampler.has("slices")) {
        search.sampling.slices = static_cast<int>(sampler.at("slices").integer());
        if (search.sampling.slices < 0) {
          throw DataError(sampler.at("slices").where(), "negative slice count",
                          std::to_string(search.sampling.slices), "0 (sampler default) or more");
        }
      }
      if (sampler.has("slices_per_dimension")) {
        search.sampling.slices_per_dimension = sampler.at("slices_per_dimension").number();
        if (!(search.sampling.slices_per_dimension >= 0.0)) {
          throw DataError(sampler.at("slices_per_dimension").where(), "negative slices per dimension",
                          std::to_string(search.sampling.slices_per_dimension), "0 (unused) or more");
        }
      }
      if (sampler.has("clustering")) search.sampling.clustering = sampler.at("clustering").boolean();
      if (sampler.has("polish_calls")) {
        search.sampling.polish_calls = static_cast<int>(sampler.at("polish_calls").integer());
        if (search.sampling.polish_calls < 0) {
          throw DataError(sampler.at("polish_calls").where(), "negative polish call count",
                          std::to_string(search.sampling.polish_calls), "0 (no polish) or more");
        }
      }
      if (sampler.has("method")) {
        search.sampling.method = sampler.at("method").string();
        try {
          sampler::parse_method(search.sampling.method);
        } catch (const std::exception&) {
          throw DataError(sampler.at("method").where(), "unknown sampler method", search.sampling.method,
                          "auto, uniform, slice or walk");
        }
      }
      if (sampler.has("search")) {
        search.sampling.search = sampler.at("search").string();
        if (search.sampling.search != "nested" && search.sampling.search != "optimise") {
          throw DataError(sampler.at("search").where(), "unknown search kind", search.sampling.search, "nested or optimise");
        }
      }
      if (sampler.has("polish_method")) {
        search.sampling.polish_method = sampler.at("polish_method").string();
        if (search.sampling.polish_method != "nelder_mead" && search.sampling.polish_method != "bobyqa") {
          throw DataError(sampler.at("polish_method").where(), "unknown polish method", search.sampling.polish_method,
                          "nelder_mead or bobyqa");
        }
      }
      for (const auto& [key, target] : {std::pair<const char*, int*>{"screen_draws", &search.sampling.screen_draws},
                                        std::pair<const char*, int*>{"polish_starts", &search.sampling.polish_starts},
                                        std::pair<const char*, int*>{"ensemble_steps", &search.sampling.ensemble_steps}}) {
        if (!sampler.has(key)) continue;
        *target = static_cast<int>(sampler.at(key).integer());
        if (*target < 0) throw DataError(sampler.at(key).where(), "a negative count", std::to_string(*target), "0 or more");
      }
      search.sampling.screen_parameters = sampler.has("screen_parameters") ? sampler.at("screen_parameters").raw()
                                          : search.sampling.screen_draws > 0 ? io::Json::array({"*"})
                                                                             : io::Json::array();
      if (sampler.has("start_step")) {
        search.start_step = sampler.at("start_step").number();
        if (!(search.start_step > 0.0 && search.start_step <= 0.5)) {
          throw DataError(sampler.at("start_step").where(), "a unit-cube step out of range",
                          std::to_string(search.start_step), "in (0, 0.5]");
        }
      }
      if (search.sampling.search != "optimise" &&
          (sampler.has("start_step") || sampler.has("screen_draws") || sampler.has("polish_starts"))) {
        throw DataError(sampler.where(), "start_step, screen_draws and polish_starts belong to an optimised search", {},
                        "\"search\": \"optimise\"");
      }
      if (search.sampling.search == "optimise") {
        if (search.priors_from.empty()) {
          throw DataError(node.at("sampler").where(), "an optimised search starts from an earlier search's maximum",
                          "no priors_from", "priors_from naming an earlier search");
        }
        if (search.sampling.polish_calls <= 0) {
          throw DataError(sampler.where(), "an optimised search needs a call budget", {}, "polish_calls > 0");
        }
      }
      if (search.sampling.live_points < 2) {
        throw DataError(sampler.at("live_points").where(), "too few live points",
                        std::to_string(search.sampling.live_points), "at least 2");
      }
    }
    search.likelihood = node.has("likelihood") ? node.at("likelihood").raw() : io::Json::object();
    pipeline.searches.push_back(std::move(search));
  }
  return pipeline;
}

const SearchSpec* Pipeline::find(const std::string& name) const {
  for (const auto& search : searches) {
    if (search.name == name) return &search;
  }
  return nullptr;
}

bool has_stellar_placeholder(const io::Json& model) {
  if (!model.contains("mass")) return false;
  for (const auto& entry : model["mass"]) {
    if (entry.value("type", "") == "stellar") return true;
  }
  return false;
}

io::Json expand_stellar(const io::Json& model, const io::JsonNode& light) {
  io::Json out = model;
  io::Json mass = io::Json::array();
  const io::JsonNode components = light.has("mass") ? light.at("mass") : light.at("source");
  for (const auto& entry : model["mass"]) {
    if (entry.value("type", "") != "stellar") {
      mass.push_back(entry);
      continue;
    }
    const std::string name = entry.value("name", std::string("stars"));
    if (!entry.contains("mass_to_light")) {
      throw DataError(core::Location{light.file(), "stellar"}, "the stellar entry needs a mass_to_light prior");
    }
    if (components.size() == 0) throw DataError(components.where(), "the light model has no profiles");
    for (std::size_t i = 0; i < components.size(); ++i) {
      io::Json profile = components.at(i).raw();
      const std::string type = profile.value("type", "");
      if (type != "cored_sersic" && type != "sersic" && type != "mge") {
        throw DataError(components.at(i).where(), "a stellar component must be a Sersic-family profile or an MGE",
                        "\"" + type + "\"", "cored_sersic, sersic or mge");
      }
      profile["name"] = i == 0 ? name : name + "_" + std::to_string(i);
      profile["mass_to_light"] =
          i == 0 ? entry["mass_to_light"] : io::Json{{"same_as", name + ".mass_to_light"}};
      mass.push_back(profile);
    }
  }
  out["mass"] = mass;
  return out;
}

}  // namespace sublens::pipeline
