#include "model/parameterisation.hpp"

#include "core/error.hpp"
#include "cosmology/cosmology.hpp"
#include "geometry/ellipse.hpp"

namespace sublens::model {

using core::DataError;
using core::Location;

namespace {

// A parameter entry is a number (fixed), {"fixed": v} (fixed), or any other object (prior).
bool is_fixed(const io::JsonNode& node, double& value) {
  // Prior objects are recognised by their keys; anything else is refused with the forms.
  if (node.is_number()) {
    value = node.number();
    return true;
  }
  if (node.is_object() && node.has("fixed") && node.size() == 1) {
    value = node.at("fixed").number();
    return true;
  }
  if (!node.is_object()) {
    throw DataError(node.where(), "expected a number or a prior object",
                    io::json_type_name(node.raw()),
                    "a number, {\"uniform\":[a,b]}, {\"log_uniform\":[a,b]}, "
                    "{\"gaussian\":[mu,sigma],\"limits\":[a,b]} or {\"fixed\":v}");
  }
  return false;
}

}  // namespace

ProfileGroupParameterisation::ProfileGroupParameterisation(
    const io::JsonNode& list, const std::string& group, std::vector<FreeParameter>& free) {
  std::vector<io::JsonNode> entries;
  if (list.is_array()) {
    for (std::size_t i = 0; i < list.size(); ++i) entries.push_back(list.at(i));
  } else {
    entries.push_back(list);
  }
  const auto& registry = profiles::Registry::instance();
  for (std::size_t p = 0; p < entries.size(); ++p) {
    const io::JsonNode& node = entries[p];
    // Free parameters are named "<name>.<key>" when the profile has a "name", otherwise
    // "<group>[<index>].<key>"; names must be unique across the model.
    const std::string prefix =
        node.has("name") ? node.at("name").string() : group + "[" + std::to_string(p) + "]";
    profiles::ProfileSpec spec;
    spec.type = node.at("type").string();
    spec.role = group == "source" ? profiles::ProfileRole::kLight : profiles::ProfileRole::kMass;
    spec.name = node.string_or("name", "");
    const profiles::ProfileType& type = registry.require(spec.type, node.at("type").where());
    bool components = false;

    // Records one value: fixed into the spec, or a new free parameter and slot.
    auto take = [&](const io::JsonNode& value_node, profiles::ParameterValues& values,
                    int component, const std::string& key, const std::string& name) {
      double value = 0;
      // {"same_as": "stars.mass_to_light"} ties this value to an earlier free parameter
      // (one mass-to-light ratio shared by the stellar components of the decomposed model).
      if (value_node.is_object() && value_node.has("same_as")) {
        const std::string target = value_node.at("same_as").string();
        for (std::size_t i = 0; i < free.size(); ++i) {
          if (free[i].name == target) {
            values[key] = 0.0;
            slots_.push_back({p, component, key, i});
            return;
          }
        }
        throw DataError(value_node.at("same_as").where(), "no earlier free parameter of that name",
                        "\"" + target + "\"", "the name of a free parameter defined before it");
      }
      if (is_fixed(value_node, value)) {
        values[key] = value;
        return;
      }
      values[key] = 0.0;
      slots_.push_back({p, component, key, free.size()});
      free.push_back({name, value_node.raw(), value_node.where()});
    };

    auto read_values = [&](const io::JsonNode& object, const std::vector<profiles::ParameterInfo>& infos,
                           bool centre, bool elliptical, profiles::ParameterValues& values,
                           int component, const std::string& name_prefix, bool& uses_e) {
      std::vector<std::string> allowed = {"type", "name"};
      if (centre) {
        allowed.push_back("centre");
        if (object.has("centre")) {
          const io::JsonNode c = object.at("centre");
          if (!c.is_array() || c.size() != 2) {
            throw DataError(c.where(), "centre must be [x, y]", io::json_type_name(c.raw()));
          }
          take(c.at(0), values, component, "centre_x", name_prefix + ".centre_x");
          take(c.at(1), values, component, "centre_y", name_prefix + ".centre_y");
        } else {
          values["centre_x"] = values["centre_y"] = 0.0;
        }
      }
      if (elliptical) {
        for (const char* key : {"q", "phi", "e1", "e2"}) allowed.push_back(key);
        const bool qphi = object.has("q") || object.has("phi");
        uses_e = object.has("e1") || object.has("e2");
        if (qphi && uses_e) throw DataError(object.where(), "give either q and phi or e1 and e2, not both");
        for (const char* key : uses_e ? std::vector<const char*>{"e1", "e2"}
                                      : std::vector<const char*>{"q", "phi"}) {
          if (object.has(key)) {
            take(object.at(key), values, component, key, name_prefix + "." + key);
          } else {
            values[key] = std::string(key) == "q" ? 1.0 : 0.0;
          }
        }
      }
      for (const auto& info : infos) {
        allowed.push_back(info.name);
        if (object.has(info.name)) {
          take(object.at(info.name), values, component, info.name, name_prefix + "." + info.name);
        } else if (info.has_default) {
          values[info.name] = info.default_value;
        } else {
          throw DataError(Location{object.file(), object.path().empty() ? info.name
                                                                        : object.path() + "." + info.name},
                          "missing parameter of " + spec.type);
        }
      }
      return allowed;
    };

    if (type.component_parameters.empty()) {
      auto allowed = read_values(node, type.parameters_for(spec.role), type.has_centre, type.elliptical,
                                 spec.values, -1, prefix, components);
      node.reject_unknown_keys(allowed);
    } else {
      bool unused = false;
      auto allowed = read_values(node, type.parameters_for(spec.role), type.has_centre, false, spec.values, -1,
                                 prefix, unused);
      allowed.push_back("gaussians");
      allowed.push_back("name");
      node.reject_unknown_keys(allowed);
      const io::JsonNode items = node.at("gaussians");
      for (std::size_t i = 0; i < items.size(); ++i) {
        profiles::ParameterValues values;
        bool item_uses_e = false;
        auto item_allowed = read_values(items.at(i), type.component_parameters, false, true, values,
                                        static_cast<int>(i),
                                        prefix + ".gaussians[" + std::to_string(i) + "]", item_uses_e);
        items.at(i).reject_unknown_keys(item_allowed);
        if (item_uses_e) components = true;
        spec.components.push_back(values);
      }
    }
    templates_.push_back(spec);
    uses_components_.push_back(components);
    locations_.push_back(node.where());
  }
}

namespace {
void normalise_ellipticity(profiles::ParameterValues& values) {
  auto e1 = values.find("e1");
  if (e1 == values.end()) return;
  const double e1v = e1->second, e2v = values["e2"];
  const auto qp = geometry::axis_ratio_angle_from_components(e1v, e2v);
  values.erase("e1");
  values.erase("e2");
  values["q"] = qp.q;
  values["phi"] = qp.phi;
}
}  // namespace

bool ProfileGroupParameterisation::instance(const double* theta,
                                            std::vector<profiles::ProfileSpec>& specs,
                                            std::string* reason) const {
  specs = templates_;
  for (const auto& slot : slots_) {
    auto& spec = specs[slot.profile];
    auto& values = slot.component < 0 ? spec.values : spec.components[slot.component];
    values[slot.key] = theta[slot.theta_index];
  }
  for (std::size_t p = 0; p < specs.size(); ++p) {
    auto& spec = specs[p];
    if (uses_components_[p]) {
      normalise_ellipticity(spec.values);
      for (auto& component : spec.components) normalise_ellipticity(component);
    }
    auto bad_q = [](const profiles::ParameterValues& values) {
      auto q = values.find("q");
      return q != values.end() && !(q->second > 0.0 && q->second <= 1.0);
    };
    bool invalid = bad_q(spec.values);
    for (const auto& component : spec.components) invalid = invalid || bad_q(component);
    if (invalid) {
      if (reason) *reason = locations_[p].str() + ": axis ratio outside (0, 1]";
      return false;
    }
    try {
      profiles::validate_spec(spec, locations_[p]);
    } catch (const core::Error& error) {
      if (reason) *reason = error.what();
      return false;
    }
  }
  return true;
}

ModelParameterisation ModelParameterisation::from_json(const io::JsonNode& model) {
  ModelParameterisation out;
  if (model.has("redshifts")) {
    const io::JsonNode z = model.at("redshifts");
    out.z_lens_ = z.at("lens").number();
    out.z_source_ = z.at("source").number();
    if (!(out.z_lens_ > 0 && out.z_source_ > out.z_lens_)) {
      throw DataError(z.where(), "redshifts must satisfy 0 < lens < source",
                      core::to_string_exact(out.z_lens_) + ", " + core::to_string_exact(out.z_source_));
    }
  }
  out.cosmology_ = model.string_or("cosmology", "planck15");
  if (model.has("cosmology")) cosmology::require_known_cosmology_name(out.cosmology_, model.at("cosmology").where());
  model.reject_unknown_keys({"schema", "version", "redshifts", "cosmology", "mass", "source",
                             "provenance", "description"});
  if (model.has("mass")) out.mass_ = ProfileGroupParameterisation(model.at("mass"), "mass", out.free_);
  if (model.has("source")) {
    const io::JsonNode source = model.at("source");
    out.source_json_ = source.raw();
    const bool parametric =
        source.is_array() || profiles::Registry::instance().find(source.at("type").string());
    if (parametric) out.source_ = ProfileGroupParameterisation(source, "source", out.free_);
  }
  for (std::size_t i = 0; i < out.free_.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (out.free_[i].name == out.free_[j].name) {
        throw DataError(out.free_[i].where, "two free parameters share a name", out.free_[i].name,
                        "unique profile \"name\" values");
      }
    }
  }
  return out;
}

std::vector<std::string> ModelParameterisation::names() const {
  std::vector<std::string> list;
  for (const auto& parameter : free_) list.push_back(parameter.name);
  return list;
}

io::Json ModelParameterisation::instance_json(const double* theta) const {
  io::Json out = io::make_document("sublens/model", 1);
  out["redshifts"] = {{"lens", z_lens_}, {"source", z_source_}};
  out["cosmology"] = cosmology_;
  std::vector<profiles::ProfileSpec> specs;
  std::string reason;
  if (!mass_.instance(theta, specs, &reason)) throw DataError(reason);
  io::Json mass = io::Json::array();
  for (const auto& spec : specs) mass.push_back(profiles::spec_to_json(spec));
  out["mass"] = mass;
  if (source_.size() > 0) {
    if (!source_.instance(theta, specs, &reason)) throw DataError(reason);
    io::Json source = io::Json::array();
    for (const auto& spec : specs) source.push_back(profiles::spec_to_json(spec));
    out["source"] = source;
  } else if (!source_json_.is_null()) {
    out["source"] = source_json_;
  }
  return out;
}

}  // namespace sublens::model
