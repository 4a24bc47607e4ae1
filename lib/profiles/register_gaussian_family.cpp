// Registers gaussian, mge, sersic, cored_sersic and nfw (issue 3's table). nfw_m200 needs
// lib/cosmology and is registered where that lands.
#include <limits>

#include "profiles/gaussian.hpp"
#include "profiles/mge.hpp"
#include "profiles/nfw.hpp"
#include "profiles/registry.hpp"
#include "profiles/sersic.hpp"

namespace sublens::profiles {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
// Smallest positive double: "strictly positive" as an inclusive lower bound.
constexpr double kPositive = std::numeric_limits<double>::min();

double get(const ParameterValues& values, const std::string& key) { return values.at(key); }

ParameterInfo required(std::string name, double lower, double upper, std::string unit,
                       std::string description) {
  return {std::move(name), lower, upper, false, 0.0, std::move(unit), std::move(description)};
}

ParameterInfo optional(std::string name, double lower, double upper, double fallback,
                       std::string unit, std::string description) {
  return {std::move(name), lower, upper, true, fallback, std::move(unit), std::move(description)};
}

ParameterInfo sigma_info() {
  return required("sigma", kPositive, kInfinity, "arcsec",
                  "circularised Gaussian width: exp(-(q x'^2 + y'^2/q)/(2 sigma^2))");
}

// The Sersic-family shape parameters shared by the mass and light forms.
std::vector<ParameterInfo> sersic_shape(bool cored) {
  std::vector<ParameterInfo> list = {
      required("intensity", 0.0, kInfinity, "e-/pix/s",
               cored ? "surface brightness at the break radius" : "surface brightness at R_e"),
      required("effective_radius", kPositive, kInfinity, "arcsec",
               "circularised half-light radius R_e"),
      required("sersic_index", 0.2, 10.0, "", "Sersic index n (Ciotti-Bertin b_n)")};
  if (cored) {
    list.push_back(required("radius_break", 0.0, kInfinity, "arcsec", "core (break) radius r_b"));
    list.push_back(optional("gamma", 0.0, 1.9, 0.0, "", "inner logarithmic slope (paper: 0)"));
    list.push_back(optional("alpha", 0.1, 100.0, 2.0, "", "transition sharpness (paper: 2)"));
  }
  return list;
}

ParameterInfo mass_to_light_info() {
  return optional("mass_to_light", 0.0, kInfinity, 1.0, "", "kappa = mass_to_light * I");
}

SersicShape read_sersic(const ParameterValues& v, bool cored) {
  SersicShape s;
  s.cored = cored;
  s.intensity = get(v, "intensity");
  s.effective_radius = get(v, "effective_radius");
  s.sersic_index = get(v, "sersic_index");
  if (cored) {
    s.radius_break = get(v, "radius_break");
    s.gamma = get(v, "gamma");
    s.alpha = get(v, "alpha");
  }
  return s;
}

}  // namespace

void register_gaussian_family(Registry& registry) {
  {
    ProfileType t;
    t.type = "gaussian";
    t.description = "elliptical Gaussian, kappa0 exp(-(q x'^2 + y'^2/q)/(2 sigma^2)); "
                    "deflection by Shajib 2019 eq. 43";
    t.parameters = {required("kappa0", 0.0, kInfinity, "", "peak convergence"), sigma_info()};
    t.light_parameters = {required("intensity", 0.0, kInfinity, "e-/pix/s",
                                   "peak surface brightness"),
                          sigma_info()};
    t.make_mass = [](const ProfileSpec& spec, const ProfileContext&) -> MassProfilePtr {
      const auto& v = spec.values;
      return std::make_shared<GaussianMass>(get(v, "centre_x"), get(v, "centre_y"), get(v, "q"),
                                            get(v, "phi"), get(v, "kappa0"), get(v, "sigma"));
    };
    t.make_light = [](const ProfileSpec& spec, const ProfileContext&) -> LightProfilePtr {
      const auto& v = spec.values;
      return std::make_shared<GaussianLight>(get(v, "centre_x"), get(v, "centre_y"),
                                             get(v, "q"), get(v, "phi"), get(v, "intensity"),
                                             get(v, "sigma"));
    };
    registry.add(std::move(t));
  }
  {
    ProfileType t;
    t.type = "mge";
    t.description = "sum of elliptical Gaussians sharing a centre (what mge-fit writes)";
    t.elliptical = false;  // each component carries its own q, phi
    t.component_parameters = {required("kappa0", 0.0, kInfinity, "", "peak convergence"),
                              sigma_info()};
    // An MGE of the light as the decomposed model's stars (kappa = Psi x the light's MGE), the
    // alternative to the paper's 3 cored Sersics: --stellar takes mge-fit's output.
    t.parameters = {mass_to_light_info()};
    t.make_mass = [](const ProfileSpec& spec, const ProfileContext&) -> MassProfilePtr {
      const double mass_to_light = get(spec.values, "mass_to_light");
      std::vector<GaussianComponent> gaussians;
      for (const auto& c : spec.components) {
        gaussians.push_back({mass_to_light * get(c, "kappa0"), get(c, "sigma"), get(c, "q"), get(c, "phi")});
      }
      return std::make_shared<MgeMass>(get(spec.values, "centre_x"),
                                       get(spec.values, "centre_y"), gaussians);
    };
    registry.add(std::move(t));
  }
  for (const bool cored : {false, true}) {
    ProfileType t;
    t.type = cored ? "cored_sersic" : "sersic";
    t.description = cored ? "cored Sersic (Graham et al. 2003), R = sqrt(q x'^2 + y'^2/q); "
                            "mass kappa = mass_to_light I, deflection by Gaussian decomposition"
                          : "Sersic, R = sqrt(q x'^2 + y'^2/q); mass kappa = mass_to_light I, "
                            "deflection by Gaussian decomposition";
    t.light_parameters = sersic_shape(cored);
    t.parameters = t.light_parameters;
    t.parameters.push_back(mass_to_light_info());
    t.make_mass = [cored](const ProfileSpec& spec,
                          const ProfileContext& context) -> MassProfilePtr {
      const auto& v = spec.values;
      const auto settings =
          DecompositionSettings::sersic_family(context.numerics, get(v, "effective_radius"),
                                               cored ? get(v, "radius_break") : 0.0);
      return std::make_shared<SersicMass>(get(v, "centre_x"), get(v, "centre_y"), get(v, "q"),
                                          get(v, "phi"), read_sersic(v, cored),
                                          get(v, "mass_to_light"), settings);
    };
    t.make_light = [cored](const ProfileSpec& spec, const ProfileContext&) -> LightProfilePtr {
      const auto& v = spec.values;
      return std::make_shared<SersicLight>(get(v, "centre_x"), get(v, "centre_y"), get(v, "q"),
                                           get(v, "phi"), read_sersic(v, cored));
    };
    registry.add(std::move(t));
  }
  {
    ProfileType t;
    t.type = "nfw";
    t.description = "NFW, kappa = 2 kappa_s F(R/r_s), R = sqrt(x'^2 + y'^2/q^2); q = 1 analytic, "
                    "q < 1 by an exact series inside the deflection window (X = R/r_s < ~0.8), by Gaussian "
                    "decomposition elsewhere";
    t.parameters = {required("kappa_s", 0.0, kInfinity, "", "kappa_s = rho_s r_s / Sigma_cr"),
                    required("scale_radius", kPositive, kInfinity, "arcsec", "r_s")};
    t.make_mass = [](const ProfileSpec& spec, const ProfileContext& context) -> MassProfilePtr {
      const auto& v = spec.values;
      const double cx = get(v, "centre_x"), cy = get(v, "centre_y"), rs = get(v, "scale_radius");
      // The window is about the origin; the decomposition's is about the profile's centre.
      const double window = context.deflection_window > 0.0 ? context.deflection_window + std::hypot(cx, cy) : 0.0;
      // Inside the window the exact series when it can serve it, else Gaussians fitted there.
      std::optional<DecompositionSettings> inside;
      if (window > 0.0) inside = DecompositionSettings::nfw_window(context.numerics, rs, window);
      return make_nfw(cx, cy, get(v, "q"), get(v, "phi"), get(v, "kappa_s"), rs,
                      DecompositionSettings::nfw(context.numerics, rs), window, inside);
    };
    registry.add(std::move(t));
  }
}

}  // namespace sublens::profiles
