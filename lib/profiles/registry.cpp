#include "profiles/registry.hpp"

#include "core/error.hpp"
#include "geometry/ellipse.hpp"

namespace sublens::profiles {

using core::DataError;
using core::Location;

const Registry& Registry::instance() {
  static const Registry registry = [] {
    Registry r;
    register_gaussian_family(r);
    register_power_law_family(r);
    register_subhalo_profiles(r);
    return r;
  }();
  return registry;
}

void Registry::add(ProfileType type) {
  const std::string name = type.type;
  if (types_.count(name)) throw core::InternalError("profile type registered twice: " + name);
  types_.emplace(name, std::move(type));
}

const ProfileType* Registry::find(const std::string& type) const {
  auto found = types_.find(type);
  return found == types_.end() ? nullptr : &found->second;
}

std::vector<std::string> Registry::names() const {
  std::vector<std::string> list;
  for (const auto& [name, type] : types_) list.push_back(name);
  return list;
}

const ProfileType& Registry::require(const std::string& type, const Location& where) const {
  if (const ProfileType* found = find(type)) return *found;
  std::string known;
  for (const auto& name : names()) known += (known.empty() ? "" : ", ") + name;
  throw DataError(where, "unknown profile type", "\"" + type + "\"", "one of " + known);
}

namespace {

void check_bounds(const ParameterInfo& info, double value, const Location& where) {
  if (!(value >= info.lower && value <= info.upper)) {
    throw DataError(where, "parameter out of range", core::to_string_exact(value),
                    "a value in [" + core::to_string_exact(info.lower) + ", " +
                        core::to_string_exact(info.upper) + "]");
  }
}

Location child(const Location& where, const std::string& key) {
  return {where.file, where.item.empty() ? key : where.item + "." + key};
}

// Reads the parameters of `infos` from `node` into `values`, plus centre and ellipticity.
void read_parameters(const io::JsonNode& node, const std::vector<ParameterInfo>& infos,
                     bool has_centre, bool elliptical, ParameterValues& values) {
  std::vector<std::string> allowed = {"type", "name"};
  if (has_centre) {
    allowed.push_back("centre");
    if (node.has("centre")) {
      const auto centre = node.at("centre").numbers();
      if (centre.size() != 2) {
        throw DataError(node.at("centre").where(), "centre must be [x, y]",
                        std::to_string(centre.size()) + " numbers");
      }
      values["centre_x"] = centre[0];
      values["centre_y"] = centre[1];
    } else {
      values["centre_x"] = 0.0;
      values["centre_y"] = 0.0;
    }
  }
  if (elliptical) {
    for (const char* key : {"q", "phi", "e1", "e2"}) allowed.push_back(key);
    const bool qphi = node.has("q") || node.has("phi");
    const bool comps = node.has("e1") || node.has("e2");
    if (qphi && comps) {
      throw DataError(node.where(), "give either q and phi or e1 and e2, not both");
    }
    if (comps) {
      const double e1 = node.number_or("e1", 0.0), e2 = node.number_or("e2", 0.0);
      const auto qp = geometry::axis_ratio_angle_from_components(e1, e2);
      values["q"] = qp.q;
      values["phi"] = qp.phi;
    } else {
      const double q = node.number_or("q", 1.0);
      if (!(q > 0.0 && q <= 1.0)) {
        throw DataError(node.has("q") ? node.at("q").where() : node.where(),
                        "axis ratio out of range", core::to_string_exact(q), "0 < q <= 1");
      }
      values["q"] = q;
      values["phi"] = node.number_or("phi", 0.0);
    }
  }
  // Unknown keys first: a misspelled parameter is named as such, not reported as missing.
  for (const auto& info : infos) allowed.push_back(info.name);
  node.reject_unknown_keys(allowed);
  for (const auto& info : infos) {
    if (node.has(info.name)) {
      const double value = node.at(info.name).number();
      check_bounds(info, value, node.at(info.name).where());
      values[info.name] = value;
    } else if (info.has_default) {
      values[info.name] = info.default_value;
    } else {
      throw DataError(child(node.where(), info.name), "missing parameter of " +
                                                         node.at("type").string());
    }
  }
}

}  // namespace

ProfileSpec parse_profile_spec(const io::JsonNode& node, ProfileRole role) {
  ProfileSpec spec;
  spec.type = node.at("type").string();
  spec.role = role;
  spec.name = node.string_or("name", "");
  const ProfileType& type = Registry::instance().require(spec.type, node.at("type").where());
  if (type.component_parameters.empty()) {
    read_parameters(node, type.parameters_for(role), type.has_centre, type.elliptical,
                    spec.values);
    return spec;
  }
  // Composite (mge): a shared centre and a list of components.
  const io::JsonNode list = node.at("gaussians");
  if (list.size() == 0) throw DataError(list.where(), "empty list of components");
  std::vector<std::string> allowed = {"type", "name", "centre", "gaussians"};
  for (const auto& info : type.parameters) allowed.push_back(info.name);
  node.reject_unknown_keys(allowed);
  if (node.has("centre")) {
    const auto centre = node.at("centre").numbers();
    if (centre.size() != 2) throw DataError(node.at("centre").where(), "centre must be [x, y]");
    spec.values["centre_x"] = centre[0];
    spec.values["centre_y"] = centre[1];
  } else {
    spec.values["centre_x"] = spec.values["centre_y"] = 0.0;
  }
  for (const auto& info : type.parameters) {
    if (node.has(info.name)) {
      check_bounds(info, node.at(info.name).number(), node.at(info.name).where());
      spec.values[info.name] = node.at(info.name).number();
    } else if (info.has_default) {
      spec.values[info.name] = info.default_value;
    } else {
      throw DataError(child(node.where(), info.name), "missing parameter of " + spec.type);
    }
  }
  for (std::size_t i = 0; i < list.size(); ++i) {
    ParameterValues component;
    const io::JsonNode item = list.at(i);
    std::vector<std::string> item_allowed = {"q", "phi", "e1", "e2"};
    // Components have no centre and no type of their own.
    ParameterValues scratch;
    io::Json patched = item.raw();
    patched["type"] = spec.type;
    const io::JsonNode patched_node(patched, item.file(), item.path());
    read_parameters(patched_node, type.component_parameters, false, true, component);
    spec.components.push_back(component);
  }
  return spec;
}

void validate_spec(const ProfileSpec& spec, const Location& where) {
  const ProfileType& type = Registry::instance().require(spec.type, where);
  auto check_all = [&](const std::vector<ParameterInfo>& infos, const ParameterValues& values,
                       const Location& at) {
    for (const auto& info : infos) {
      auto found = values.find(info.name);
      if (found == values.end()) throw DataError(child(at, info.name), "missing parameter");
      check_bounds(info, found->second, child(at, info.name));
    }
  };
  check_all(type.parameters_for(spec.role), spec.values, where);
  for (std::size_t i = 0; i < spec.components.size(); ++i) {
    check_all(type.component_parameters, spec.components[i],
              child(where, "gaussians[" + std::to_string(i) + "]"));
  }
}

io::Json spec_to_json(const ProfileSpec& spec) {
  const ProfileType& type = Registry::instance().require(spec.type, {});
  io::Json out = io::Json::object();
  out["type"] = spec.type;
  if (!spec.name.empty()) out["name"] = spec.name;
  auto value = [](const ParameterValues& values, const std::string& name) {
    auto found = values.find(name);
    return found == values.end() ? 0.0 : found->second;
  };
  if (type.has_centre) out["centre"] = {value(spec.values, "centre_x"), value(spec.values, "centre_y")};
  if (type.elliptical && type.component_parameters.empty()) {
    out["q"] = value(spec.values, "q");
    out["phi"] = value(spec.values, "phi");
  }
  for (const auto& info : type.parameters_for(spec.role)) {
    out[info.name] = value(spec.values, info.name);
  }
  if (!type.component_parameters.empty()) {
    io::Json list = io::Json::array();
    for (const auto& component : spec.components) {
      io::Json item = io::Json::object();
      for (const auto& info : type.component_parameters) item[info.name] = value(component, info.name);
      item["q"] = value(component, "q");
      item["phi"] = value(component, "phi");
      list.push_back(item);
    }
    out["gaussians"] = list;
  }
  return out;
}

MassProfilePtr make_mass_profile(const ProfileSpec& spec, const ProfileContext& context) {
  const ProfileType& type = Registry::instance().require(spec.type, {});
  if (!type.make_mass) {
    throw DataError(Location{}, "profile type has no mass form", "\"" + spec.type + "\"",
                    "a mass profile");
  }
  return type.make_mass(spec, context);
}

LightProfilePtr make_light_profile(const ProfileSpec& spec, const ProfileContext& context) {
  const ProfileType& type = Registry::instance().require(spec.type, {});
  if (!type.make_light) {
    throw DataError(Location{}, "profile type has no light form", "\"" + spec.type + "\"",
                    "a light profile (sersic, cored_sersic, gaussian)");
  }
  return type.make_light(spec, context);
}

}  // namespace sublens::profiles
