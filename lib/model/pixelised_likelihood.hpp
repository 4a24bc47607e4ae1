// The imaging likelihood of a lens model with a pixelised source (paper §3.1.2; issue 7
// item 3): the Bayesian evidence of a linear source inversion (lib/inversion/solve.hpp,
// notes/pyautolens.md §6) as a function of the mass parameters and of the regularisation
// coefficients.
//
// The model's "source" entry (kept raw by ModelParameterisation, which parses only light
// profiles) reads
//   {"type": "pixelised", "mesh": "magnification", "mesh_shape": [ny, nx]}      or
//   {"type": "pixelised", "mesh": "brightness", "pixels": N}   (+ "weight_floor", "weight_power")
// (+ optional "interpolation": "nearest_cell" (the paper's Voronoi cells, the default) or
// "delaunay" (barycentric weights, lib/inversion/settings.hpp))
// with "regularisation": {"type": "constant", "coefficient": v}
//                     or {"type": "adaptive", "inner": v, "outer": v, "signal_scale": v}.
// Each v is a number or a prior. The priors become extra free parameters appended *after*
// the model's own (ModelParameterisation is left untouched): theta = [model free parameters,
// source.regularisation.<key> in the order coefficient | inner, outer, signal_scale], named
// "source.regularisation.<key>". mesh_shape and pixels are fixed integers (the paper's
// free mesh sizes are not sampled here).
//
// Per evaluation: deflections of the InversionProblem's sub-pixels (settings.sub_grid, 4x4
// by default as in Table 1) and of the image-plane mesh centres (magnification grid, or
// the brightness KMeans centres computed once from the adapt image) summed over
// profiles::make_mass_profile of each mass spec; traced = theta - alpha; inversion::solve.
// A core::NumericalError from the inversion (degenerate mesh, non-positive-definite
// system, ...) or a parameter vector outside a profile's limits gives ln Z = -inf.
//
// Thread-safe: the problem is immutable; each concurrent call takes its own
// InversionWorkspace from a small pool (the workspace caches the symbolic factorisation).
#pragma once

#include <memory>
#include <cstdint>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "imaging/dataset.hpp"
#include "inversion/pixelisation.hpp"
#include "inversion/problem.hpp"
#include "inversion/regularisation.hpp"
#include "inversion/solve.hpp"
#include "io/json.hpp"
#include "model/imaging_likelihood.hpp"
#include "model/parameterisation.hpp"

namespace sublens::model {

// The parsed pixelised source entry.
struct PixelisedSourceSpec {
  enum class Mesh { kMagnification, kBrightness };
  Mesh mesh = Mesh::kMagnification;
  int grid_ny = 30, grid_nx = 30;        // magnification mesh
  inversion::BrightnessSettings brightness;  // brightness mesh (pixels, floor, power, seed)
  inversion::Regularisation::Kind regularisation = inversion::Regularisation::Kind::kConstant;
  // One slot per regularisation coefficient: the keys of the entry, in theta order.
  struct Slot {
    std::string key;          // "coefficient" | "inner" | "outer" | "signal_scale"
    double value = 0;         // when fixed
    int theta_offset = -1;    // index among the extra parameters, -1 when fixed
  };
  std::vector<Slot> slots;
  std::vector<FreeParameter> free_parameters;  // the extra parameters, named source.regularisation.<key>
  std::optional<inversion::Interpolation> interpolation;  // "interpolation" when given

  // The brightness mesh and the adaptive regularisation are built from an adapt image
  // (notes/pyautolens.md §6.1, §7 search [3]); the magnification mesh + constant scheme not.
  bool needs_adapt_image() const {
    return mesh == Mesh::kBrightness || regularisation == inversion::Regularisation::Kind::kAdaptiveBrightness;
  }
  // `source` (the entry this spec was parsed from) with each free coefficient replaced by
  // its value in theta_extra: the fixed source entry a later search can reuse.
  io::Json instance_json(const io::Json& source, const double* theta_extra) const;

  static bool is_pixelised(const io::Json& source);
  // Throws core::DataError naming the key on a malformed entry.
  static PixelisedSourceSpec from_json(const io::JsonNode& source);
  // The regularisation for theta_extra (the extra parameters; an adapt image for adaptive).
  inversion::Regularisation regularisation_for(const double* theta_extra,
                                               std::span<const double> adapt_image) const;
};

// A pixelised fit's images and the inversion's numbers.
struct PixelisedFit {
  FitImages images;
  inversion::InversionResult inversion;
};

class PixelisedLikelihood {
 public:
  // settings.mask_radius as ImagingLikelihood (intersected with the dataset's MASK);
  // inversion.sub_grid is the inversion's sub-grid (LikelihoodSettings::sub_grid is ignored).
  // `model` supplies the source entry; its free parameters are counted so that the extra
  // parameters follow them.
  PixelisedLikelihood(const imaging::Dataset& dataset, const ModelParameterisation& model,
                      const LikelihoodSettings& settings,
                      const inversion::InversionSettings& inversion = {});

  // The adapt image (one value per masked pixel, e.g. a previous fit's model image passed
  // through inversion::adapt_image_with_floor): needed by the brightness mesh and the
  // adaptive regularisation; the brightness centres are recomputed here. Not thread-safe
  // against concurrent log_likelihood calls (set it before sampling).
  void set_adapt_image(std::vector<double> adapt_image);

  // All free parameters: the model's, then the source's extra ones.
  std::vector<FreeParameter> free_parameters(const ModelParameterisation& model) const;
  std::vector<std::string> names(const ModelParameterisation& model) const;

  // ln Z for a full parameter vector; -inf for a rejected point (never throws for that).
  double log_likelihood(const ModelParameterisation& model, const double* theta) const;
  // ln Z for concrete mass specs and extra parameters; throws core::NumericalError when the
  // inversion rejects the point.
  PixelisedFit fit(const profiles::ProfileContext& context, const std::vector<profiles::ProfileSpec>& mass,
                   const double* theta_extra) const;
  // The fit at a full parameter vector (throws DataError outside a profile's limits).
  PixelisedFit fit(const ModelParameterisation& model, const double* theta) const;
  FitImages images(const ModelParameterisation& model, const double* theta) const {
    return fit(model, theta).images;
  }

  // The points log_likelihood rejected because the inversion failed (core::NumericalError:
  // degenerate mesh, non-positive-definite F + H, singular H, uniform solution): their
  // number, and the first one's message and parameter vector, for the search's result.
  struct Rejections {
    long count = 0;
    std::string first_message;
    std::vector<double> first_theta;
  };
  Rejections rejections() const;
  // The points the positions threshold (LikelihoodSettings::positions) rejected; 0 without one.
  long positions_rejections() const { return positions_ ? positions_->rejections() : 0; }

  // The image-plane source-pixel centres traced on each call (the magnification grid, or the
  // brightness KMeans centres of the adapt image); InputError before a needed adapt image.
  const inversion::Points& mesh_centres() const { return image_plane_centres(); }
  const std::vector<double>& adapt_image() const { return adapt_image_; }

  const inversion::InversionProblem& problem() const { return *problem_; }
  const PixelisedSourceSpec& source() const { return source_; }
  std::size_t model_parameter_count() const { return model_parameters_; }

 private:
  const inversion::Points& image_plane_centres() const;
  inversion::InversionResult invert(const profiles::ProfileContext& context,
                                    const std::vector<profiles::ProfileSpec>& mass, const double* theta_extra) const;
  std::unique_ptr<inversion::InversionWorkspace> take_workspace() const;
  void give_back(std::unique_ptr<inversion::InversionWorkspace> workspace) const;

  int ny_ = 0, nx_ = 0;
  PixelisedSourceSpec source_;
  std::size_t model_parameters_ = 0;
  std::unique_ptr<inversion::InversionProblem> problem_;
  std::vector<double> adapt_image_;
  inversion::Points centres_;  // image plane; traced each call
  bool centres_ready_ = false;
  void set_centres(inversion::Points centres);
  // The Psi = 1 deflections of the decomposed model's stars at the sub-pixels and at centres_.
  std::unique_ptr<LinearMassCache> sub_pixel_cache_, centre_cache_;
  double sub_pixel_radius_max_ = 0.0, centre_radius_max_ = 0.0;  // the deflection window [arcsec]
  std::unique_ptr<PositionsCheck> positions_;  // when the settings have positions
  mutable std::mutex pool_mutex_;
  mutable std::mutex rejections_mutex_;
  mutable Rejections rejections_;
  mutable std::vector<std::unique_ptr<inversion::InversionWorkspace>> pool_;
  // Tells this object's traced points apart from another's in the per-thread tracing cache
  // (a new object may take a destroyed one's address).
  std::uint64_t identity_ = 0;
};

}  // namespace sublens::model
