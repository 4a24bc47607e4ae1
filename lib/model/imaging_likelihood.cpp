// The per-ray loops (beta = theta - alpha, the cached stars' psi * alpha) vectorise only with
// GCC's dynamic cost model (the project's -O2 "very cheap" model refuses loops of unknown trip
// count; they ran scalar, ~3% of an eBPL likelihood): set for this file, before any header, as
// in profiles/power_law.cpp. Element-wise loops only, so the results are bit-identical.
#pragma GCC optimize("vect-cost-model=dynamic")

#include "model/imaging_likelihood.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.hpp"

namespace sublens::model {

namespace {
constexpr double kTwoPi = 6.283185307179586476925286766559;

}  // namespace

LikelihoodSettings LikelihoodSettings::from_json(const io::JsonNode& node, bool allow_extra) {
  LikelihoodSettings settings;
  if (!allow_extra) node.reject_unknown_keys({"mask_radius", "sub_grid", "blurring_sub_grid", "positions"});
  if (node.has("positions")) settings.positions = PositionsThreshold::from_json(node.at("positions"));
  settings.mask_radius = node.number_or("mask_radius", settings.mask_radius);
  if (node.has("sub_grid")) settings.sub_grid = static_cast<int>(node.at("sub_grid").integer());
  if (node.has("blurring_sub_grid")) {
    settings.blurring_sub_grid = static_cast<int>(node.at("blurring_sub_grid").integer());
    if (settings.blurring_sub_grid < 0 || settings.blurring_sub_grid > 16) {
      throw core::DataError(node.where(), "blurring_sub_grid out of range", std::to_string(settings.blurring_sub_grid),
                            "0 (as sub_grid) to 16");
    }
  }
  if (!(settings.mask_radius > 0)) {
    throw core::DataError(node.where(), "mask_radius must be positive", core::to_string_exact(settings.mask_radius));
  }
  if (settings.sub_grid < 1 || settings.sub_grid > 16) {
    throw core::DataError(node.where(), "sub_grid out of range", std::to_string(settings.sub_grid), "1 to 16");
  }
  return settings;
}

io::Json LikelihoodSettings::to_json() const {
  io::Json json = {{"mask_radius", mask_radius}, {"sub_grid", sub_grid}};
  // Written only when not the default, so the settings of every result with a 1x1 ring (and
  // all with sub_grid 1, where the ring's sub-grid makes no difference) read the same.
  if (blurring_sub_grid != 1) json["blurring_sub_grid"] = blurring_sub_grid;
  if (positions.enabled()) json["positions"] = positions.to_json();
  return json;
}

imaging::Mask fit_mask(const imaging::Dataset& dataset, const LikelihoodSettings& settings) {
  imaging::Mask mask = imaging::circular_mask(dataset.ny(), dataset.nx(), dataset.pixel_scale, settings.mask_radius);
  if (dataset.mask) mask = mask && *dataset.mask;
  if (!mask.any()) {
    throw core::DataError(core::Location{"", "likelihood.mask_radius"}, "the mask leaves no pixels",
                          "mask radius " + core::to_string_exact(settings.mask_radius) + "\" on " +
                              std::to_string(dataset.nx()) + " x " + std::to_string(dataset.ny()) + " pixels of " +
                              core::to_string_exact(dataset.pixel_scale) + "\"" +
                              (dataset.mask ? " and the dataset's MASK" : ""),
                          "a mask that covers at least one pixel centre");
  }
  return mask;
}

ImagingLikelihood::ImagingLikelihood(const imaging::Dataset& dataset, const LikelihoodSettings& settings)
    : settings_(settings), ny_(dataset.ny()), nx_(dataset.nx()), pixel_scale_(dataset.pixel_scale) {
  mask_ = fit_mask(dataset, settings);
  // The two 1-D passes for a separable PSF (Table 1's Gaussian): ~4x fewer taps; ln L moves by
  // rounding only.
  convolver_ = std::make_unique<imaging::Convolver>(mask_, dataset.psf, /*separable=*/true);
  const lensing::ImageShape shape{ny_, nx_, pixel_scale_};
  mask_grid_ = lensing::ImageGrid::from_pixels(shape, convolver_->mask_pixels(), settings.sub_grid);
  blurring_grid_ = lensing::ImageGrid::from_pixels(
      shape, convolver_->blurring_pixels(), settings.blurring_sub_grid > 0 ? settings.blurring_sub_grid : settings.sub_grid);
  ray_x_.assign(mask_grid_.x(), mask_grid_.x() + mask_grid_.ray_count());
  ray_y_.assign(mask_grid_.y(), mask_grid_.y() + mask_grid_.ray_count());
  ray_x_.insert(ray_x_.end(), blurring_grid_.x(), blurring_grid_.x() + blurring_grid_.ray_count());
  ray_y_.insert(ray_y_.end(), blurring_grid_.y(), blurring_grid_.y() + blurring_grid_.ray_count());
  for (std::size_t k = 0; k < ray_x_.size(); ++k) {
    ray_radius_max_ = std::max(ray_radius_max_, std::hypot(ray_x_[k], ray_y_[k]));
  }
  linear_cache_ = std::make_unique<LinearMassCache>(ray_x_.data(), ray_y_.data(), ray_x_.size());
  if (settings.positions.enabled()) positions_ = std::make_unique<PositionsCheck>(settings.positions);
  for (int index : convolver_->mask_pixels()) {
    const double value = dataset.data.data()[index];
    const double sigma = dataset.noise.data()[index];
    data_.push_back(value);
    inverse_variance_.push_back(1.0 / (sigma * sigma));
    log_normalisation_ -= 0.5 * std::log(kTwoPi * sigma * sigma);
  }
}

std::vector<ImagingLikelihood::MassTerm> ImagingLikelihood::mass_terms(
    const profiles::ProfileContext& model_context, const std::vector<profiles::ProfileSpec>& mass) const {
  // Deflections are only ever asked at these rays: decompositions may be fitted inside them.
  profiles::ProfileContext context = model_context;
  context.deflection_window = ray_radius_max_;
  std::vector<MassTerm> terms;
  for (std::size_t i = 0; i < mass.size(); ++i) {
    const profiles::ProfileSpec& spec = mass[i];
    if (const LinearMassCache::Unit* cached = linear_cache_->unit(i, spec, context)) {
      terms.push_back({nullptr, cached, spec.values.at("mass_to_light")});
      continue;
    }
    terms.push_back({profiles::make_mass_profile(spec, context), nullptr, 0.0});
  }
  return terms;
}

void ImagingLikelihood::deflections(const std::vector<MassTerm>& terms, std::size_t start, std::size_t count,
                                    double* alpha_x, double* alpha_y) const {
  std::fill(alpha_x, alpha_x + count, 0.0);
  std::fill(alpha_y, alpha_y + count, 0.0);
  for (const MassTerm& term : terms) {
    if (term.cache) {
      const double psi = term.mass_to_light;
      const double* cx = term.cache->alpha_x.data() + start;
      const double* cy = term.cache->alpha_y.data() + start;
      for (std::size_t k = 0; k < count; ++k) {
        alpha_x[k] += psi * cx[k];
        alpha_y[k] += psi * cy[k];
      }
    } else {
      term.profile->add_deflections(ray_x_.data() + start, ray_y_.data() + start, count, alpha_x, alpha_y);
    }
  }
}

void ImagingLikelihood::model_image(const profiles::ProfileContext& context,
                                    const std::vector<profiles::ProfileSpec>& mass,
                                    const std::vector<profiles::ProfileSpec>& source,
                                    std::vector<double>& out) const {
  const std::size_t n = ray_x_.size();
  const std::vector<MassTerm> terms = mass_terms(context, mass);
  std::vector<profiles::LightProfilePtr> lights;
  for (const auto& spec : source) lights.push_back(profiles::make_light_profile(spec, context));
  thread_local std::vector<double> intensity, binned;
  intensity.assign(n, 0.0);
  // Deflections, traced positions and source light one block of rays at a time, so that the
  // profiles' passes over the rays stay in L1 (over all 53k rays at once each pass went
  // through memory: ~10% of an eBPL likelihood).
  constexpr std::size_t kRays = 1024;
  alignas(64) double bx[kRays], by[kRays];
  for (std::size_t start = 0; start < n; start += kRays) {
    const std::size_t m = std::min(kRays, n - start);
    deflections(terms, start, m, bx, by);
    // beta = theta - alpha, in place.
    for (std::size_t k = 0; k < m; ++k) {
      bx[k] = ray_x_[start + k] - bx[k];
      by[k] = ray_y_[start + k] - by[k];
    }
    for (const auto& light : lights) light->add_intensity(bx, by, m, intensity.data() + start);
  }
  const std::size_t mask_pixels = mask_grid_.pixel_count(), blurring_pixels = blurring_grid_.pixel_count();
  binned.resize(mask_pixels + blurring_pixels);
  mask_grid_.bin(intensity.data(), binned.data());
  blurring_grid_.bin(intensity.data() + mask_grid_.ray_count(), binned.data() + mask_pixels);
  out.resize(mask_pixels);
  convolver_->convolve(binned.data(), binned.data() + mask_pixels, out.data());
}

double ImagingLikelihood::log_likelihood(const profiles::ProfileContext& context,
                                         const std::vector<profiles::ProfileSpec>& mass,
                                         const std::vector<profiles::ProfileSpec>& source) const {
  thread_local std::vector<double> model;
  model_image(context, mass, source, model);
  double chi_squared = 0;
  for (std::size_t i = 0; i < data_.size(); ++i) {
    const double residual = data_[i] - model[i];
    chi_squared += residual * residual * inverse_variance_[i];
  }
  if (!std::isfinite(chi_squared)) return -std::numeric_limits<double>::infinity();
  return -0.5 * chi_squared + log_normalisation_;
}

double ImagingLikelihood::log_likelihood(const ModelParameterisation& model, const double* theta) const {
  thread_local std::vector<profiles::ProfileSpec> mass, source;
  if (!model.mass_instance(theta, mass) || !model.source_instance(theta, source)) {
    return -std::numeric_limits<double>::infinity();
  }
  profiles::ProfileContext context;
  context.z_lens = model.z_lens();
  context.z_source = model.z_source();
  context.cosmology = model.cosmology();
  if (positions_) {
    profiles::ProfileContext windowed = context;
    windowed.deflection_window = ray_radius_max_;
    if (!positions_->passes(windowed, mass)) return -std::numeric_limits<double>::infinity();
  }
  return log_likelihood(context, mass, source);
}

FitImages ImagingLikelihood::images(const profiles::ProfileContext& context,
                                    const std::vector<profiles::ProfileSpec>& mass,
                                    const std::vector<profiles::ProfileSpec>& source) const {
  std::vector<double> model;
  model_image(context, mass, source, model);
  FitImages out;
  out.model = io::Image::Zero(ny_, nx_);
  out.residual = io::Image::Zero(ny_, nx_);
  out.normalised_residual = io::Image::Zero(ny_, nx_);
  out.mask = io::Image::Zero(ny_, nx_);
  const auto& pixels = convolver_->mask_pixels();
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    const double residual = data_[i] - model[i];
    out.model.data()[pixels[i]] = model[i];
    out.residual.data()[pixels[i]] = residual;
    out.normalised_residual.data()[pixels[i]] = residual * std::sqrt(inverse_variance_[i]);
    out.mask.data()[pixels[i]] = 1.0;
    out.chi_squared += residual * residual * inverse_variance_[i];
  }
  out.pixels = pixels.size();
  out.log_likelihood = -0.5 * out.chi_squared + log_normalisation_;
  return out;
}

}  // namespace sublens::model
