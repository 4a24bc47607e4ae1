#include "lensing/lens_model.hpp"

#include <algorithm>

#include "core/error.hpp"
#include "cosmology/cosmology.hpp"

namespace sublens::lensing {

using core::DataError;
using core::Location;

namespace {

// Rays per block: the coordinates and partial sums of one block stay in L1/L2 while every
// profile of the model adds to them.
constexpr std::size_t kRayBlock = 1024;

std::vector<profiles::ProfileSpec> parse_list(const io::JsonNode& node, profiles::ProfileRole role) {
  std::vector<profiles::ProfileSpec> specs;
  if (node.is_array()) {
    for (std::size_t i = 0; i < node.size(); ++i) specs.push_back(profiles::parse_profile_spec(node.at(i), role));
  } else {
    specs.push_back(profiles::parse_profile_spec(node, role));
  }
  return specs;
}

void require_kind(const io::JsonNode& list, bool mass) {
  const auto check = [&](const io::JsonNode& item) {
    const auto& type = profiles::Registry::instance().require(item.at("type").string(),
                                                              item.at("type").where());
    if (mass && !type.make_mass) {
      throw DataError(item.at("type").where(), "not a mass profile", "\"" + type.type + "\"",
                      "a mass profile type");
    }
    if (!mass && !type.make_light) {
      throw DataError(item.at("type").where(), "not a light profile", "\"" + type.type + "\"",
                      "a light profile type (sersic, cored_sersic, gaussian)");
    }
  };
  if (list.is_array()) {
    for (std::size_t i = 0; i < list.size(); ++i) check(list.at(i));
  } else {
    check(list);
  }
}

// A light profile times a constant (for models built from profiles without specs).
class ScaledLight final : public profiles::LightProfile {
 public:
  ScaledLight(profiles::LightProfilePtr inner, double factor) : inner_(std::move(inner)), factor_(factor) {}
  std::string type() const override { return inner_->type(); }
  void add_intensity(const double* x, const double* y, std::size_t n, double* intensity) const override {
    std::vector<double> own(n, 0.0);
    inner_->add_intensity(x, y, n, own.data());
    for (std::size_t i = 0; i < n; ++i) intensity[i] += factor_ * own[i];
  }

 private:
  profiles::LightProfilePtr inner_;
  double factor_;
};

// The parameter that sets a light profile's amplitude.
std::string amplitude_key(const profiles::ProfileSpec& spec, std::size_t index) {
  for (const char* key : {"intensity", "kappa0"}) {
    if (spec.values.count(key)) return key;
  }
  throw DataError(Location{"model", "source[" + std::to_string(index) + "]"},
                  "cannot scale the brightness of this light profile", """ + spec.type + """,
                  "a profile with an \"intensity\" parameter");
}

}  // namespace

LensModel LensModel::from_profiles(const profiles::ProfileContext& context,
                                   std::vector<profiles::MassProfilePtr> mass,
                                   std::vector<profiles::LightProfilePtr> source) {
  LensModel model;
  model.context_ = context;
  model.mass_ = std::move(mass);
  model.source_ = std::move(source);
  return model;
}

LensModel LensModel::combine(const std::vector<LensModel>& parts, const std::vector<std::string>& labels) {
  if (parts.empty()) throw core::InternalError("LensModel::combine: no parts");
  if (parts.size() == 1) return parts.front();
  const profiles::ProfileContext& first = parts.front().context();
  std::vector<profiles::ProfileSpec> mass, source;
  std::string source_label;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const LensModel& part = parts[i];
    const std::string label = i < labels.size() ? labels[i] : "model " + std::to_string(i + 1);
    if (!part.has_specs()) throw core::InternalError("LensModel::combine: a part has no specs");
    const auto& c = part.context();
    if (c.z_lens != first.z_lens || c.z_source != first.z_source) {
      throw DataError(Location{label, "redshifts"}, "redshifts differ from the first model's",
                      core::to_string_exact(c.z_lens) + ", " + core::to_string_exact(c.z_source),
                      core::to_string_exact(first.z_lens) + ", " + core::to_string_exact(first.z_source));
    }
    if (c.cosmology != first.cosmology) {
      throw DataError(Location{label, "cosmology"}, "cosmology differs from the first model's",
                      "\"" + c.cosmology + "\"", "\"" + first.cosmology + "\"");
    }
    mass.insert(mass.end(), part.mass_specs().begin(), part.mass_specs().end());
    if (part.has_source()) {
      if (!source.empty()) {
        throw DataError(Location{label, "source"}, "a second source among the combined models",
                        {}, "a source in at most one (already in " + source_label + ")");
      }
      source = part.source_specs();
      source_label = label;
    }
  }
  return LensModel(first, std::move(mass), std::move(source));
}

LensModel LensModel::with_source_scaled(double factor) const {
  if (source_specs_.size() == source_.size()) {
    auto specs = source_specs_;
    for (std::size_t i = 0; i < specs.size(); ++i) specs[i].values[amplitude_key(specs[i], i)] *= factor;
    LensModel scaled = *this;
    scaled.source_specs_ = std::move(specs);
    scaled.source_.clear();
    for (const auto& spec : scaled.source_specs_) scaled.source_.push_back(profiles::make_light_profile(spec, context_));
    return scaled;
  }
  LensModel scaled = *this;
  for (auto& profile : scaled.source_) profile = std::make_shared<ScaledLight>(profile, factor);
  return scaled;
}

LensModel::LensModel(const profiles::ProfileContext& context, std::vector<profiles::ProfileSpec> mass,
                     std::vector<profiles::ProfileSpec> source)
    : context_(context), mass_specs_(std::move(mass)), source_specs_(std::move(source)) {
  for (std::size_t i = 0; i < mass_specs_.size(); ++i) {
    profiles::validate_spec(mass_specs_[i], Location{"model", "mass[" + std::to_string(i) + "]"});
  }
  for (std::size_t i = 0; i < source_specs_.size(); ++i) {
    profiles::validate_spec(source_specs_[i], Location{"model", "source[" + std::to_string(i) + "]"});
  }
  build();
}

void LensModel::build() {
  mass_.clear();
  source_.clear();
  for (const auto& spec : mass_specs_) mass_.push_back(profiles::make_mass_profile(spec, context_));
  for (const auto& spec : source_specs_) source_.push_back(profiles::make_light_profile(spec, context_));
}

LensModel LensModel::from_json(const io::JsonNode& root, SourcePolicy policy) {
  if (!root.is_object()) {
    throw DataError(root.where(), "not a JSON object", io::json_type_name(root.raw()),
                    std::string("an object with \"schema\": \"") + kModelSchema + "\"");
  }
  const std::string schema = root.at("schema").string();
  const std::int64_t version = root.at("version").integer();
  if (schema != kModelSchema || version != kModelVersion) {
    throw DataError(Location{root.file(), "schema"}, "wrong schema or version",
                    "\"" + schema + "\" version " + std::to_string(version),
                    std::string("\"") + kModelSchema + "\" version " + std::to_string(kModelVersion));
  }
  root.reject_unknown_keys({"schema", "version", "name", "description", "provenance", "redshifts",
                            "cosmology", "mass", "source", "notes"});
  LensModel model;
  const io::JsonNode redshifts = root.at("redshifts");
  redshifts.reject_unknown_keys({"lens", "source"});
  model.context_.z_lens = redshifts.at("lens").number();
  model.context_.z_source = redshifts.at("source").number();
  if (!(model.context_.z_lens > 0)) {
    throw DataError(redshifts.at("lens").where(), "lens redshift must be positive",
                    core::to_string_exact(model.context_.z_lens), "z > 0");
  }
  if (!(model.context_.z_source > model.context_.z_lens)) {
    throw DataError(redshifts.at("source").where(), "source must lie behind the lens",
                    core::to_string_exact(model.context_.z_source),
                    "z_source > z_lens = " + core::to_string_exact(model.context_.z_lens));
  }
  model.context_.cosmology = root.string_or("cosmology", "planck15");
  if (root.has("cosmology")) cosmology::require_known_cosmology_name(model.context_.cosmology, root.at("cosmology").where());

  const io::JsonNode mass = root.at("mass");
  if (!mass.is_array()) {
    throw DataError(mass.where(), "expected a list of mass profiles", io::json_type_name(mass.raw()));
  }
  require_kind(mass, true);
  model.mass_specs_ = parse_list(mass, profiles::ProfileRole::kMass);

  if (policy != SourcePolicy::kIgnore) {
    if (root.has("source")) {
      const io::JsonNode source = root.at("source");
      require_kind(source, false);
      model.source_specs_ = parse_list(source, profiles::ProfileRole::kLight);
    } else if (policy == SourcePolicy::kRequired) {
      throw DataError(Location{root.file(), "source"}, "missing key", {},
                      "a light profile or a list of them");
    }
  }
  model.build();
  return model;
}

LensModel LensModel::read(const std::string& path, SourcePolicy policy) {
  const io::JsonDocument document = io::read_json(path);
  return from_json(io::JsonNode(document), policy);
}

LensModel LensModel::with_deflection_window(double radius) const {
  if (!has_specs()) return *this;
  profiles::ProfileContext context = context_;
  context.deflection_window = radius;
  return LensModel(context, mass_specs_, source_specs_);
}

LensModel LensModel::with_source(std::vector<profiles::ProfileSpec> source) const {
  if (mass_specs_.size() != mass_.size()) {
    LensModel model = *this;
    model.source_specs_ = std::move(source);
    model.source_.clear();
    for (const auto& spec : model.source_specs_) model.source_.push_back(profiles::make_light_profile(spec, context_));
    return model;
  }
  return LensModel(context_, mass_specs_, std::move(source));
}

LensModel LensModel::with_extra_mass(const profiles::ProfileSpec& spec) const {
  auto mass = mass_specs_;
  mass.push_back(spec);
  return LensModel(context_, std::move(mass), source_specs_);
}

void LensModel::deflections(const double* x, const double* y, std::size_t n, double* alpha_x,
                            double* alpha_y) const {
  for (std::size_t start = 0; start < n; start += kRayBlock) {
    const std::size_t count = std::min(kRayBlock, n - start);
    std::fill_n(alpha_x + start, count, 0.0);
    std::fill_n(alpha_y + start, count, 0.0);
    for (const auto& profile : mass_) {
      profile->add_deflections(x + start, y + start, count, alpha_x + start, alpha_y + start);
    }
  }
}

void LensModel::convergence(const double* x, const double* y, std::size_t n, double* kappa) const {
  for (std::size_t start = 0; start < n; start += kRayBlock) {
    const std::size_t count = std::min(kRayBlock, n - start);
    std::fill_n(kappa + start, count, 0.0);
    for (const auto& profile : mass_) profile->add_convergence(x + start, y + start, count, kappa + start);
  }
}

void LensModel::source_intensity(const double* beta_x, const double* beta_y, std::size_t n,
                                 double* intensity) const {
  for (std::size_t start = 0; start < n; start += kRayBlock) {
    const std::size_t count = std::min(kRayBlock, n - start);
    std::fill_n(intensity + start, count, 0.0);
    for (const auto& profile : source_) {
      profile->add_intensity(beta_x + start, beta_y + start, count, intensity + start);
    }
  }
}

io::Json LensModel::to_json() const {
  if (!has_specs()) throw core::InternalError("LensModel::to_json: a model built from profiles has no specs");
  io::Json document = io::make_document(kModelSchema, kModelVersion);
  document["redshifts"] = {{"lens", context_.z_lens}, {"source", context_.z_source}};
  document["cosmology"] = context_.cosmology;
  io::Json mass = io::Json::array();
  for (const auto& spec : mass_specs_) mass.push_back(profiles::spec_to_json(spec));
  document["mass"] = mass;
  if (!source_specs_.empty()) {
    io::Json source = io::Json::array();
    for (const auto& spec : source_specs_) source.push_back(profiles::spec_to_json(spec));
    document["source"] = source;
  }
  return document;
}

}  // namespace sublens::lensing
