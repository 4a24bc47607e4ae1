// A concrete lens model: the mass profiles of the lens plane (the subhalo is one more entry)
// and the source's light profiles, read from a model JSON (DESIGN.md §4):
//   {"schema": "sublens/model", "version": 1,
//    "redshifts": {"lens": 0.2, "source": 2.5}, "cosmology": "planck15",
//    "mass": [{"type": "mge", ...}, {"type": "nfw_m200", "centre": [0.81, 0.12], "m200": 5e9}],
//    "source": {"type": "cored_sersic", ...}   (one light profile or a list of them)}
// Every parameter here is a number; models with priors are model::ModelParameterisation's.
// Single lens plane: beta = theta - alpha(theta), alpha the sum over all mass profiles.
// Units: arcsec; kappa dimensionless; intensities e-/pix/s.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "io/json.hpp"
#include "profiles/profile.hpp"
#include "profiles/registry.hpp"

namespace sublens::lensing {

inline constexpr const char* kModelSchema = "sublens/model";
inline constexpr int kModelVersion = 1;

// What the reader does with the "source" entry.
enum class SourcePolicy {
  kIgnore,    // lens-eval: only the mass matters (the source may be a pixelisation)
  kOptional,  // parse it when present
  kRequired,  // DataError naming the file when missing
};

class LensModel {
 public:
  LensModel() = default;
  // From specs built in code (e.g. by a sampler); validated against the registry's bounds.
  LensModel(const profiles::ProfileContext& context, std::vector<profiles::ProfileSpec> mass,
            std::vector<profiles::ProfileSpec> source);

  // From profiles built in code (tests, or callers holding profiles already). Such a model
  // has no specs: to_json() refuses it, and with_source / with_extra_mass need specs.
  static LensModel from_profiles(const profiles::ProfileContext& context,
                                 std::vector<profiles::MassProfilePtr> mass,
                                 std::vector<profiles::LightProfilePtr> source);

  // A parsed "sublens/model" document; schema and version are checked.
  static LensModel from_json(const io::JsonNode& root, SourcePolicy policy = SourcePolicy::kOptional);
  // Reads a model file ("-" for stdin).
  static LensModel read(const std::string& path, SourcePolicy policy = SourcePolicy::kOptional);

  const profiles::ProfileContext& context() const { return context_; }
  const std::vector<profiles::ProfileSpec>& mass_specs() const { return mass_specs_; }
  const std::vector<profiles::ProfileSpec>& source_specs() const { return source_specs_; }
  const std::vector<profiles::MassProfilePtr>& mass() const { return mass_; }
  const std::vector<profiles::LightProfilePtr>& source() const { return source_; }
  bool has_source() const { return !source_.empty(); }
  // False for models made by from_profiles.
  bool has_specs() const {
    return mass_specs_.size() == mass_.size() && source_specs_.size() == source_.size();
  }

  // One model holding the mass profiles of all `parts` in order (e.g. the stellar and the dark
  // MGE of mge-fit), with the first source found. DataError naming labels[i] when the
  // redshifts or cosmologies differ or two parts carry a source.
  static LensModel combine(const std::vector<LensModel>& parts, const std::vector<std::string>& labels);

  // The same lens with other source profiles.
  LensModel with_source(std::vector<profiles::ProfileSpec> source) const;
  // The same lens with every source profile's brightness multiplied by `factor` (the
  // "intensity" parameter of each spec; profiles without specs are wrapped).
  LensModel with_source_scaled(double factor) const;
  // The same model with its profiles rebuilt for deflections asked only within `radius`
  // arcsec of the origin (ProfileContext::deflection_window: the elliptical NFW is then exact
  // there, by its series, as in the imaging likelihood). Models without specs are returned as
  // they are.
  LensModel with_deflection_window(double radius) const;
  // The same model with one more mass profile (e.g. a subhalo).
  LensModel with_extra_mass(const profiles::ProfileSpec& spec) const;

  // alpha = sum over the mass profiles, overwriting the outputs (zeros for an empty model).
  // Works in blocks of rays so all profiles reuse the same cached coordinates.
  void deflections(const double* x, const double* y, std::size_t n, double* alpha_x,
                   double* alpha_y) const;
  void convergence(const double* x, const double* y, std::size_t n, double* kappa) const;
  // Source-plane surface brightness (sum of the source profiles), overwriting `intensity`.
  void source_intensity(const double* beta_x, const double* beta_y, std::size_t n,
                        double* intensity) const;

  // The model as a "sublens/model" document (every parameter a number).
  io::Json to_json() const;

 private:
  void build();
  profiles::ProfileContext context_;
  std::vector<profiles::ProfileSpec> mass_specs_, source_specs_;
  std::vector<profiles::MassProfilePtr> mass_;
  std::vector<profiles::LightProfilePtr> source_;
};

}  // namespace sublens::lensing
