// The imaging likelihood of a parametric-source lens model (paper §3.1; issue 6 item 1):
//   parameters -> profiles -> ray tracing of the masked pixels' sub-grid (2x2 by default)
//   and of the blurring region -> source light -> sub-pixel mean -> PSF blurring (the
//   blurring region's light spills into the mask) -> ln L = -1/2 [chi^2 + sum ln 2 pi sigma^2]
// over the mask, with the dataset's noise map (the central image already down-weighted by
// simulate's inflated noise).
//
// What never changes between calls is computed once: the grids, the PSF operator, 1/sigma^2,
// the normalisation; and the deflections of Sersic-family mass profiles whose parameters
// other than mass_to_light stay the same (the decomposed model's stars, paper §3.1.1),
// which are linear in the mass-to-light ratio and so are cached at Psi = 1 and scaled.
// Thread-safe: the sampler's parallel chains call it concurrently.
#pragma once

#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "imaging/convolver.hpp"
#include "imaging/dataset.hpp"
#include "io/json.hpp"
#include "lensing/grid.hpp"
#include "model/linear_mass_cache.hpp"
#include "model/parameterisation.hpp"
#include "model/positions.hpp"
#include "profiles/profile.hpp"

namespace sublens::model {

struct LikelihoodSettings {
  double mask_radius = 3.0;  // arcsec, circular about (0, 0), intersected with the dataset MASK
  int sub_grid = 2;          // sub-pixels per side for fitting (4 for simulation)
  // Sub-pixels per side of the blurring ring (the pixels outside the mask whose light the PSF
  // spills into it); 0 = sub_grid. 1 by default, as the paper's software: PyAutoArray's
  // blurring grid comes from Mask2D.blurring_mask_from, which returns a mask of sub_size 1,
  // whatever the fit's sub_size (notes/pyautolens.md §6.2). ~11% fewer rays for a 3" mask at
  // 2x2. Its simulator evaluates the whole padded image on the sub-grid (as simulate does),
  // so a noiseless image is fitted exactly only with 0 here.
  int blurring_sub_grid = 1;
  // The positions threshold (model/positions.hpp); none by default. The subhalo refine sets it.
  PositionsThreshold positions;
  // Reads {"mask_radius": .., "sub_grid": .., "blurring_sub_grid": .., "positions": {..}}
  // (blurring_sub_grid 0 to 16); unknown keys are refused unless `allow_extra`. to_json writes
  // blurring_sub_grid only when it is not the default 1, and positions only when set.
  static LikelihoodSettings from_json(const io::JsonNode& node, bool allow_extra = true);
  io::Json to_json() const;
};

// The pixels a fit uses: the circle of settings.mask_radius about (0, 0) and the dataset's MASK.
// A mask that leaves none is bad input (DataError naming likelihood.mask_radius), refused before
// any operator is built on it.
imaging::Mask fit_mask(const imaging::Dataset& dataset, const LikelihoodSettings& settings);

// Images of one fit on the full image frame (zeros outside the mask).
struct FitImages {
  io::Image model;
  io::Image residual;
  io::Image normalised_residual;
  io::Image mask;  // 1 used, 0 not
  double chi_squared = 0;
  double log_likelihood = 0;
  std::size_t pixels = 0;
};

class ImagingLikelihood {
 public:
  ImagingLikelihood(const imaging::Dataset& dataset, const LikelihoodSettings& settings);

  // ln L for concrete profiles; -inf never thrown for valid specs.
  double log_likelihood(const profiles::ProfileContext& context,
                        const std::vector<profiles::ProfileSpec>& mass,
                        const std::vector<profiles::ProfileSpec>& source) const;
  // ln L for a parameter vector of `model`; -inf when the vector is outside a profile's limits.
  double log_likelihood(const ModelParameterisation& model, const double* theta) const;

  FitImages images(const profiles::ProfileContext& context, const std::vector<profiles::ProfileSpec>& mass,
                   const std::vector<profiles::ProfileSpec>& source) const;

  // The points the positions threshold rejected (0 without one).
  long positions_rejections() const { return positions_ ? positions_->rejections() : 0; }

  std::size_t pixel_count() const { return data_.size(); }
  std::size_t ray_count() const { return ray_x_.size(); }
  const imaging::Mask& mask() const { return mask_; }

 private:
  // One mass profile of a call: built, or the linear-in-M/L cache scaled by mass_to_light.
  struct MassTerm {
    profiles::MassProfilePtr profile;
    const LinearMassCache::Unit* cache = nullptr;
    double mass_to_light = 0;
  };
  std::vector<MassTerm> mass_terms(const profiles::ProfileContext& context,
                                   const std::vector<profiles::ProfileSpec>& mass) const;
  // alpha at rays [start, start + count) (mask sub-grid then blurring sub-grid).
  void deflections(const std::vector<MassTerm>& terms, std::size_t start, std::size_t count, double* alpha_x,
                   double* alpha_y) const;
  // The blurred model on the mask pixels.
  void model_image(const profiles::ProfileContext& context, const std::vector<profiles::ProfileSpec>& mass,
                   const std::vector<profiles::ProfileSpec>& source, std::vector<double>& out) const;

  LikelihoodSettings settings_;
  int ny_ = 0, nx_ = 0;
  double pixel_scale_ = 0;
  imaging::Mask mask_;
  std::unique_ptr<imaging::Convolver> convolver_;
  lensing::ImageGrid mask_grid_, blurring_grid_;
  std::vector<double> ray_x_, ray_y_;  // mask rays then blurring rays
  double ray_radius_max_ = 0;          // the farthest ray from the origin (the deflection window)
  std::vector<double> data_, inverse_variance_;
  double log_normalisation_ = 0;  // -1/2 sum ln 2 pi sigma^2
  std::unique_ptr<LinearMassCache> linear_cache_;  // at ray_x_, ray_y_
  std::unique_ptr<PositionsCheck> positions_;      // when settings.positions is set
};

}  // namespace sublens::model
