// The registry of profile types: names, parameter names and bounds, and factories.
// JSON readers, priors, tools and tests all read it, so a profile is declared once.
//
// A profile in JSON (model files, DESIGN.md §4):
//   {"type": "power_law", "centre": [x, y], "q": 0.8, "phi": 30, "einstein_radius": 1.2,
//    "slope": 2.1}
// Elliptical profiles take either "q" and "phi" (degrees, counter-clockwise from +x) or the
// paper's "e1" = f sin 2phi, "e2" = f cos 2phi. "centre" is [x, y] in arcsec. An optional
// "name" labels the profile (e.g. "lens", "shear", "subhalo") for results and prior passing.
// "mge" holds "gaussians": [{"kappa0", "sigma", "q", "phi"}, ...] sharing "centre".
#pragma once

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "core/numerics.hpp"
#include "io/json.hpp"
#include "profiles/profile.hpp"

namespace sublens::profiles {

// Values by parameter name. Elliptical profiles always hold "q" and "phi" here (the parser
// converts e1, e2), and every profile with a centre holds "centre_x" and "centre_y".
using ParameterValues = std::map<std::string, double>;

// Whether a spec describes a mass or a light profile: a few types take different parameters in
// their light form (gaussian: "intensity" instead of "kappa0"; sersic family: no
// "mass_to_light"), listed in ProfileType::light_parameters.
enum class ProfileRole { kMass, kLight };

struct ProfileSpec {
  std::string type;
  ProfileRole role = ProfileRole::kMass;
  std::string name;  // optional label ("lens", "shear", "subhalo")
  ParameterValues values;
  std::vector<ParameterValues> components;  // for composite types such as "mge"
};

// What a factory may need beyond the parameters.
struct ProfileContext {
  double z_lens = 0.2;
  double z_source = 2.5;
  std::string cosmology = "planck15";
  core::Numerics numerics;
  // Radius (arcsec, about the origin) inside which every deflection will be asked; 0 = anywhere.
  // Profiles decomposed into similar concentric elliptical Gaussians (the elliptical NFW) may
  // then be fitted only inside it: the homoeoids outside a point exert no force on it (Newton's
  // shell theorem for ellipsoidal shells), so the deflection there depends only on kappa inside.
  double deflection_window = 0.0;
};

struct ParameterInfo {
  std::string name;
  double lower;  // hard limits of validity (not priors)
  double upper;
  bool has_default = false;
  double default_value = 0;
  std::string unit;
  std::string description;
};

struct ProfileType {
  std::string type;
  std::string description;
  bool has_centre = true;
  bool elliptical = true;  // takes q, phi (or e1, e2)
  std::vector<ParameterInfo> parameters;  // the profile's own, excluding centre and ellipticity
  std::vector<ParameterInfo> component_parameters;  // for composite types
  // The light form's own parameters when they differ from `parameters`; empty = the same.
  std::vector<ParameterInfo> light_parameters;
  const std::vector<ParameterInfo>& parameters_for(ProfileRole role) const {
    return role == ProfileRole::kLight && !light_parameters.empty() ? light_parameters
                                                                     : parameters;
  }
  std::function<MassProfilePtr(const ProfileSpec&, const ProfileContext&)> make_mass;
  std::function<LightProfilePtr(const ProfileSpec&, const ProfileContext&)> make_light;
};

class Registry {
 public:
  static const Registry& instance();
  void add(ProfileType type);
  const ProfileType* find(const std::string& type) const;
  // DataError naming the location and listing the known types.
  const ProfileType& require(const std::string& type, const core::Location& where) const;
  std::vector<std::string> names() const;

 private:
  std::map<std::string, ProfileType> types_;
};

// Parses one profile object; validates names and bounds (DataError naming file and key).
ProfileSpec parse_profile_spec(const io::JsonNode& node, ProfileRole role = ProfileRole::kMass);
// Checks a spec built in code (by the model layer) against the registry's bounds.
void validate_spec(const ProfileSpec& spec, const core::Location& where);
io::Json spec_to_json(const ProfileSpec& spec);

MassProfilePtr make_mass_profile(const ProfileSpec& spec, const ProfileContext& context);
LightProfilePtr make_light_profile(const ProfileSpec& spec, const ProfileContext& context);

// Each family registers its types in its own file.
void register_gaussian_family(Registry& registry);    // gaussian, mge, sersic, cored_sersic, nfw, nfw_m200
void register_power_law_family(Registry& registry);   // sie, power_law, broken_power_law, shear
void register_subhalo_profiles(Registry& registry);   // nfw_m200 (needs lib/cosmology)

}  // namespace sublens::profiles
