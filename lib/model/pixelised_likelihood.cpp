#include "model/pixelised_likelihood.hpp"

#include <atomic>
#include <cmath>
#include <limits>

#include "core/error.hpp"

namespace sublens::model {

namespace {

constexpr double kMinusInfinity = -std::numeric_limits<double>::infinity();

profiles::ProfileContext context_of(const ModelParameterisation& model) {
  profiles::ProfileContext context;
  context.z_lens = model.z_lens();
  context.z_source = model.z_source();
  context.cosmology = model.cosmology();
  return context;
}

std::atomic<std::uint64_t> next_identity{1};

bool same_mass(const std::vector<profiles::ProfileSpec>& a, const std::vector<profiles::ProfileSpec>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].type != b[i].type || a[i].role != b[i].role || a[i].values != b[i].values ||
        a[i].components != b[i].components) {
      return false;
    }
  }
  return true;
}

// Sums every mass profile's deflection at the cache's points (x, y) and writes the traced
// points x - alpha. The stars of the decomposed model come from the cache, scaled by Psi (bench
// inversion: the three stars built per call cost 160-180 ms at the 181 k sub-pixels; the whole
// decomposed call with the cache 17-23 ms).
void trace(const profiles::ProfileContext& context, const std::vector<profiles::ProfileSpec>& mass,
           const LinearMassCache& points, const std::vector<double>& x, const std::vector<double>& y,
           std::vector<double>& traced_x, std::vector<double>& traced_y) {
  const std::size_t n = x.size();
  traced_x.assign(n, 0.0);
  traced_y.assign(n, 0.0);
  points.add_deflections(context, mass, traced_x.data(), traced_y.data());
  for (std::size_t k = 0; k < n; ++k) {
    traced_x[k] = x[k] - traced_x[k];
    traced_y[k] = y[k] - traced_y[k];
  }
}

}  // namespace

bool PixelisedSourceSpec::is_pixelised(const io::Json& source) {
  return source.is_object() && source.contains("type") && source["type"].is_string() &&
         source["type"].get<std::string>() == "pixelised";
}

PixelisedSourceSpec PixelisedSourceSpec::from_json(const io::JsonNode& source) {
  source.reject_unknown_keys({"type", "name", "mesh", "mesh_shape", "pixels", "weight_floor", "weight_power",
                              "kmeans_seed", "regularisation", "interpolation"});
  PixelisedSourceSpec out;
  const std::string mesh = source.at("mesh").string();
  if (mesh == "magnification") {
    out.mesh = Mesh::kMagnification;
    const io::JsonNode shape = source.at("mesh_shape");
    out.grid_ny = static_cast<int>(shape.at(std::size_t{0}).integer());
    out.grid_nx = static_cast<int>(shape.at(std::size_t{1}).integer());
    if (out.grid_ny < 2 || out.grid_nx < 2) {
      throw core::DataError(shape.where(), "the magnification mesh is too small",
                            std::to_string(out.grid_ny) + " x " + std::to_string(out.grid_nx),
                            "at least 2 x 2 (the paper: 20 to 45 per side)");
    }
  } else if (mesh == "brightness") {
    out.mesh = Mesh::kBrightness;
    out.brightness.pixels = static_cast<int>(source.at("pixels").integer());
    out.brightness.weight_floor = source.number_or("weight_floor", out.brightness.weight_floor);
    out.brightness.weight_power = source.number_or("weight_power", out.brightness.weight_power);
    if (source.has("kmeans_seed")) out.brightness.seed = static_cast<std::uint64_t>(source.at("kmeans_seed").integer());
    if (out.brightness.pixels < 3) {
      throw core::DataError(source.at("pixels").where(), "too few source pixels",
                            std::to_string(out.brightness.pixels), "at least 3");
    }
  } else {
    throw core::DataError(source.at("mesh").where(), "unknown mesh", mesh, "magnification or brightness");
  }

  if (source.has("interpolation")) {
    const std::string interpolation = source.at("interpolation").string();
    if (interpolation == "nearest_cell") {
      out.interpolation = inversion::Interpolation::kNearestCell;
    } else if (interpolation == "delaunay") {
      out.interpolation = inversion::Interpolation::kDelaunay;
    } else {
      throw core::DataError(source.at("interpolation").where(), "unknown interpolation", interpolation,
                            "nearest_cell or delaunay");
    }
  }

  const io::JsonNode regularisation = source.at("regularisation");
  const std::string kind = regularisation.at("type").string();
  std::vector<std::string> keys;
  if (kind == "constant") {
    out.regularisation = inversion::Regularisation::Kind::kConstant;
    keys = {"coefficient"};
  } else if (kind == "adaptive") {
    out.regularisation = inversion::Regularisation::Kind::kAdaptiveBrightness;
    keys = {"inner", "outer", "signal_scale"};
  } else {
    throw core::DataError(regularisation.at("type").where(), "unknown regularisation", kind, "constant or adaptive");
  }
  std::vector<std::string> allowed = keys;
  allowed.push_back("type");
  regularisation.reject_unknown_keys(allowed);
  for (const auto& key : keys) {
    const io::JsonNode value = regularisation.at(key);
    Slot slot;
    slot.key = key;
    if (value.is_number()) {
      slot.value = value.number();
    } else {
      slot.theta_offset = static_cast<int>(out.free_parameters.size());
      out.free_parameters.push_back(FreeParameter{"source.regularisation." + key, value.raw(), value.where()});
    }
    out.slots.push_back(slot);
  }
  return out;
}

io::Json PixelisedSourceSpec::instance_json(const io::Json& source, const double* theta_extra) const {
  io::Json out = source;
  for (const auto& slot : slots) {
    if (slot.theta_offset >= 0) out["regularisation"][slot.key] = theta_extra[slot.theta_offset];
  }
  return out;
}

inversion::Regularisation PixelisedSourceSpec::regularisation_for(const double* theta_extra,
                                                                  std::span<const double> adapt_image) const {
  std::vector<double> values;
  for (const auto& slot : slots) values.push_back(slot.theta_offset < 0 ? slot.value : theta_extra[slot.theta_offset]);
  if (regularisation == inversion::Regularisation::Kind::kConstant) return inversion::Regularisation::constant(values[0]);
  return inversion::Regularisation::adaptive(values[0], values[1], values[2], adapt_image);
}

PixelisedLikelihood::PixelisedLikelihood(const imaging::Dataset& dataset, const ModelParameterisation& model,
                                         const LikelihoodSettings& settings,
                                         const inversion::InversionSettings& inversion)
    : ny_(dataset.ny()), nx_(dataset.nx()), model_parameters_(model.free_parameters().size()) {
  identity_ = next_identity++;
  if (!PixelisedSourceSpec::is_pixelised(model.source_json())) {
    throw core::InputError(core::Location{"", "model.source"}, "the model's source is not pixelised",
                           model.source_json().dump(), "{\"type\": \"pixelised\", ...}");
  }
  source_ = PixelisedSourceSpec::from_json(io::JsonNode(model.source_json(), "", "model.source"));

  const imaging::Mask mask = fit_mask(dataset, settings);
  inversion::ImagePlane image;
  image.nx = nx_;
  image.ny = ny_;
  image.pixel_scale = dataset.pixel_scale;
  image.masked_pixels = imaging::mask_pixel_indices(mask);
  for (int index : image.masked_pixels) {
    image.data.push_back(dataset.data.data()[index]);
    image.noise.push_back(dataset.noise.data()[index]);
  }
  const io::Image& kernel = dataset.psf.kernel();
  image.psf_ny = static_cast<int>(kernel.rows());
  image.psf_nx = static_cast<int>(kernel.cols());
  image.psf.assign(kernel.data(), kernel.data() + kernel.size());  // row-major, row 0 at the bottom
  inversion::InversionSettings inversion_settings = inversion;
  if (source_.interpolation) inversion_settings.interpolation = *source_.interpolation;
  problem_ = std::make_unique<inversion::InversionProblem>(std::move(image), inversion_settings);
  for (std::size_t k = 0; k < problem_->sub_pixel_x().size(); ++k)
    sub_pixel_radius_max_ = std::max(sub_pixel_radius_max_, std::hypot(problem_->sub_pixel_x()[k], problem_->sub_pixel_y()[k]));
  sub_pixel_cache_ = std::make_unique<LinearMassCache>(problem_->sub_pixel_x().data(), problem_->sub_pixel_y().data(),
                                                       problem_->sub_pixel_x().size());
  if (settings.positions.enabled()) positions_ = std::make_unique<PositionsCheck>(settings.positions);

  if (source_.mesh == PixelisedSourceSpec::Mesh::kMagnification) {
    set_centres(inversion::magnification_grid(*problem_, source_.grid_ny, source_.grid_nx));
  }
}

void PixelisedLikelihood::set_adapt_image(std::vector<double> adapt_image) {
  if (static_cast<int>(adapt_image.size()) != problem_->pixel_count()) {
    throw core::InputError(core::Location{"", "adapt_image"}, "the adapt image has the wrong size",
                           std::to_string(adapt_image.size()), std::to_string(problem_->pixel_count()) + " masked pixels");
  }
  adapt_image_ = std::move(adapt_image);
  if (source_.mesh == PixelisedSourceSpec::Mesh::kBrightness) {
    set_centres(inversion::brightness_centres(*problem_, adapt_image_, source_.brightness));
  }
}

void PixelisedLikelihood::set_centres(inversion::Points centres) {
  centres_ = std::move(centres);
  identity_ = next_identity++;  // the per-thread tracing cache holds the old centres' tracing
  centre_cache_ = std::make_unique<LinearMassCache>(centres_.x.data(), centres_.y.data(), centres_.x.size());
  centre_radius_max_ = 0.0;
  for (std::size_t k = 0; k < centres_.x.size(); ++k)
    centre_radius_max_ = std::max(centre_radius_max_, std::hypot(centres_.x[k], centres_.y[k]));
  centres_ready_ = true;
}

const inversion::Points& PixelisedLikelihood::image_plane_centres() const {
  if (!centres_ready_) {
    throw core::InputError(core::Location{"", "model.source.mesh"}, "the brightness mesh needs an adapt image",
                           "none", "an adapt image from a previous search (set_adapt_image)");
  }
  if (source_.regularisation == inversion::Regularisation::Kind::kAdaptiveBrightness && adapt_image_.empty()) {
    throw core::InputError(core::Location{"", "model.source.regularisation"},
                           "the adaptive regularisation needs an adapt image", "none",
                           "an adapt image from a previous search (set_adapt_image)");
  }
  return centres_;
}

PixelisedLikelihood::Rejections PixelisedLikelihood::rejections() const {
  std::lock_guard<std::mutex> lock(rejections_mutex_);
  return rejections_;
}

std::vector<FreeParameter> PixelisedLikelihood::free_parameters(const ModelParameterisation& model) const {
  std::vector<FreeParameter> all = model.free_parameters();
  all.insert(all.end(), source_.free_parameters.begin(), source_.free_parameters.end());
  return all;
}

std::vector<std::string> PixelisedLikelihood::names(const ModelParameterisation& model) const {
  std::vector<std::string> all;
  for (const auto& parameter : free_parameters(model)) all.push_back(parameter.name);
  return all;
}

std::unique_ptr<inversion::InversionWorkspace> PixelisedLikelihood::take_workspace() const {
  std::lock_guard<std::mutex> lock(pool_mutex_);
  if (pool_.empty()) return std::make_unique<inversion::InversionWorkspace>();
  auto workspace = std::move(pool_.back());
  pool_.pop_back();
  return workspace;
}

void PixelisedLikelihood::give_back(std::unique_ptr<inversion::InversionWorkspace> workspace) const {
  std::lock_guard<std::mutex> lock(pool_mutex_);
  pool_.push_back(std::move(workspace));
}

inversion::InversionResult PixelisedLikelihood::invert(const profiles::ProfileContext& context,
                                                       const std::vector<profiles::ProfileSpec>& mass,
                                                       const double* theta_extra) const {
  const inversion::Points& image_centres = image_plane_centres();
  // The searches with the mass fixed (4 of the pixelised chain's 7) trace the same mass at
  // every call: the traced sub-pixels and mesh centres are kept per thread, keyed by this
  // likelihood and the mass as resolved, and reused when both repeat (2.5-2.8 ms of an
  // 8.4 ms call; the inversion then reuses its mapping as well, solve.cpp).
  struct TracingCache {
    std::uint64_t owner = 0;
    double z_lens = 0, z_source = 0;
    std::string cosmology;
    std::vector<profiles::ProfileSpec> mass;
    std::vector<double> sub_x, sub_y, centre_x, centre_y;
  };
  thread_local TracingCache cache;
  const bool same = cache.owner == identity_ && cache.z_lens == context.z_lens && cache.z_source == context.z_source &&
                    cache.cosmology == context.cosmology && same_mass(cache.mass, mass);
  if (!same) {
    cache.owner = 0;  // invalid until both tracings have finished
    // Deflections are asked only at the sub-pixels and mesh centres, as in ImagingLikelihood:
    // the elliptical NFW then uses its exact series (or Gaussians fitted) inside that radius.
    profiles::ProfileContext windowed = context;
    windowed.deflection_window = std::max(sub_pixel_radius_max_, centre_radius_max_);
    trace(windowed, mass, *sub_pixel_cache_, problem_->sub_pixel_x(), problem_->sub_pixel_y(), cache.sub_x, cache.sub_y);
    trace(windowed, mass, *centre_cache_, image_centres.x, image_centres.y, cache.centre_x, cache.centre_y);
    cache.mass = mass;
    cache.z_lens = context.z_lens, cache.z_source = context.z_source, cache.cosmology = context.cosmology;
    cache.owner = identity_;
  }
  const std::vector<double>& sub_x = cache.sub_x;
  const std::vector<double>& sub_y = cache.sub_y;
  inversion::Points traced_centres{cache.centre_x, cache.centre_y};
  const inversion::Regularisation regularisation = source_.regularisation_for(theta_extra, adapt_image_);

  // A workspace per concurrent call, returned to the pool even when solve() throws.
  struct Lease {
    const PixelisedLikelihood& owner;
    std::unique_ptr<inversion::InversionWorkspace> workspace;
    ~Lease() { owner.give_back(std::move(workspace)); }
  } lease{*this, take_workspace()};
  return inversion::solve(*problem_, sub_x.data(), sub_y.data(), traced_centres, regularisation,
                          lease.workspace.get());
}

PixelisedFit PixelisedLikelihood::fit(const profiles::ProfileContext& context,
                                      const std::vector<profiles::ProfileSpec>& mass,
                                      const double* theta_extra) const {
  PixelisedFit out;
  out.inversion = invert(context, mass, theta_extra);

  const auto& image = problem_->image();
  FitImages& images = out.images;
  images.model = io::Image::Zero(ny_, nx_);
  images.residual = io::Image::Zero(ny_, nx_);
  images.normalised_residual = io::Image::Zero(ny_, nx_);
  images.mask = io::Image::Zero(ny_, nx_);
  for (std::size_t i = 0; i < image.masked_pixels.size(); ++i) {
    const int pixel = image.masked_pixels[i];
    const double residual = image.data[i] - out.inversion.model_image[i];
    images.model.data()[pixel] = out.inversion.model_image[i];
    images.residual.data()[pixel] = residual;
    images.normalised_residual.data()[pixel] = residual / image.noise[i];
    images.mask.data()[pixel] = 1.0;
  }
  images.chi_squared = out.inversion.chi2;
  images.pixels = image.masked_pixels.size();
  images.log_likelihood = out.inversion.log_evidence;
  return out;
}

PixelisedFit PixelisedLikelihood::fit(const ModelParameterisation& model, const double* theta) const {
  std::vector<profiles::ProfileSpec> mass;
  std::string reason;
  if (!model.mass_instance(theta, mass, &reason)) throw core::DataError(reason);
  return fit(context_of(model), mass, theta + model_parameters_);
}

double PixelisedLikelihood::log_likelihood(const ModelParameterisation& model, const double* theta) const {
  thread_local std::vector<profiles::ProfileSpec> mass;
  if (!model.mass_instance(theta, mass)) return kMinusInfinity;
  const double* extra = theta + model_parameters_;
  for (const auto& slot : source_.slots) {
    const double value = slot.theta_offset < 0 ? slot.value : extra[slot.theta_offset];
    if (!(std::isfinite(value) && value >= 0)) return kMinusInfinity;  // coefficients are non-negative
  }
  if (positions_) {
    profiles::ProfileContext windowed = context_of(model);
    windowed.deflection_window = std::max(sub_pixel_radius_max_, centre_radius_max_);
    if (!positions_->passes(windowed, mass)) return kMinusInfinity;
  }
  try {
    const double log_evidence = invert(context_of(model), mass, extra).log_evidence;
    return std::isfinite(log_evidence) ? log_evidence : kMinusInfinity;
  } catch (const core::NumericalError& error) {
    // A degenerate inversion: the sampler rejects the point; the first reason is kept for
    // the search's result (a run that rejects everything then says why).
    std::lock_guard<std::mutex> lock(rejections_mutex_);
    if (rejections_.count++ == 0) {
      rejections_.first_message = error.what();
      rejections_.first_theta.assign(theta, theta + model_parameters_ + source_.free_parameters.size());
    }
    return kMinusInfinity;
  }
}

}  // namespace sublens::model
