// Deflections of mass profiles linear in their mass-to-light ratio, kappa = Psi I: the
// decomposed model's stars (He et al. 2022 §3.3, Table 3), whose shapes are fixed by the light
// fit so that Psi is their only free parameter. At a fixed set of points their deflections are
// computed once for Psi = 1 and scaled on every call: n multiply-adds instead of a Gaussian
// decomposition (30 Gaussians, Shajib 2019) and its Faddeeva evaluations at every point.
#pragma once

#include <cstddef>
#include <memory>
#include <mutex>
#include <vector>

#include "profiles/registry.hpp"

namespace sublens::model {

// A Sersic-family or MGE mass with a mass_to_light value (the decomposed model's stars).
bool is_linear_in_mass_to_light(const profiles::ProfileSpec& spec);

class LinearMassCache {
 public:
  struct Unit {
    std::vector<double> alpha_x, alpha_y;  // at the points, for mass_to_light = 1
  };
  // The points (copied).
  LinearMassCache(const double* x, const double* y, std::size_t n);

  // The Psi = 1 deflections of the mass profile at position `index` of a model's mass list,
  // computed on the first call for that index (thread-safe, with that call's context), or
  // nullptr when `spec` is not linear in Psi or differs from the spec first cached at `index`
  // in anything but mass_to_light (the caller then builds the profile).
  const Unit* unit(std::size_t index, const profiles::ProfileSpec& spec,
                   const profiles::ProfileContext& context) const;

  // Adds the deflections of `mass` at the points to alpha_x, alpha_y (n each): the linear
  // profiles from their cache scaled by mass_to_light, the others built and evaluated.
  void add_deflections(const profiles::ProfileContext& context, const std::vector<profiles::ProfileSpec>& mass,
                       double* alpha_x, double* alpha_y) const;

 private:
  struct Entry {
    std::once_flag filled;
    profiles::ProfileSpec key;  // the spec at mass_to_light = 1
    Unit unit;
  };
  std::vector<double> x_, y_;
  mutable std::vector<std::unique_ptr<Entry>> entries_;
  mutable std::mutex entries_mutex_;
};

}  // namespace sublens::model
