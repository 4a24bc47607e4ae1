#include "imaging/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.hpp"
#include "imaging/convolver.hpp"
#include "lensing/einstein_radius.hpp"
#include "lensing/tracer.hpp"

namespace sublens::imaging {

using core::DataError;
using core::InputError;
using core::Location;

namespace {

std::string noise_map_name(NoiseMapFrom from) {
  return from == NoiseMapFrom::kNoisyCounts ? "noisy_counts" : "expected_counts";
}

}  // namespace

SimulationSettings SimulationSettings::from_json(const io::JsonNode& root) {
  if (!root.is_object()) throw DataError(root.where(), "not a JSON object", io::json_type_name(root.raw()));
  const std::string schema = root.at("schema").string();
  const std::int64_t version = root.at("version").integer();
  if (schema != kSimulationSettingsSchema || version != 1) {
    throw DataError(Location{root.file(), "schema"}, "wrong schema or version",
                    "\"" + schema + "\" version " + std::to_string(version),
                    std::string("\"") + kSimulationSettingsSchema + "\" version 1");
  }
  root.reject_unknown_keys({"schema", "version", "description", "notes", "source", "image", "psf",
                            "noise", "central_image", "subhalo_positions"});
  SimulationSettings s;
  auto integer_or = [](const io::JsonNode& node, const std::string& key, int fallback) {
    return node.has(key) ? static_cast<int>(node.at(key).integer()) : fallback;
  };
  if (root.has("image")) {
    const io::JsonNode image = root.at("image");
    image.reject_unknown_keys({"pixel_scale", "sub_grid", "size", "min_half_width", "margin",
                               "extent_snr", "search_half_width", "search_sub_grid"});
    s.pixel_scale = image.number_or("pixel_scale", s.pixel_scale);
    s.sub_grid = integer_or(image, "sub_grid", s.sub_grid);
    s.size = integer_or(image, "size", s.size);
    s.min_half_width = image.number_or("min_half_width", s.min_half_width);
    s.margin = image.number_or("margin", s.margin);
    s.extent_snr = image.number_or("extent_snr", s.extent_snr);
    s.search_half_width = image.number_or("search_half_width", s.search_half_width);
    s.search_sub_grid = integer_or(image, "search_sub_grid", s.search_sub_grid);
  }
  if (root.has("psf")) {
    const io::JsonNode psf = root.at("psf");
    psf.reject_unknown_keys({"sigma", "half_width_sigmas"});
    s.psf.sigma_arcsec = psf.number_or("sigma", s.psf.sigma_arcsec);
    s.psf.half_width_sigmas = psf.number_or("half_width_sigmas", s.psf.half_width_sigmas);
  }
  if (root.has("noise")) {
    const io::JsonNode noise = root.at("noise");
    noise.reject_unknown_keys({"exposure_time", "sky", "peak_snr", "noise_map_from"});
    s.noise.exposure_time_s = noise.number_or("exposure_time", s.noise.exposure_time_s);
    s.noise.sky_e_per_pix_per_s = noise.number_or("sky", s.noise.sky_e_per_pix_per_s);
    s.peak_snr = noise.number_or("peak_snr", s.peak_snr);
    const std::string from = noise.string_or("noise_map_from", "noisy_counts");
    if (from == "noisy_counts") {
      s.noise.noise_map_from = NoiseMapFrom::kNoisyCounts;
    } else if (from == "expected_counts") {
      s.noise.noise_map_from = NoiseMapFrom::kExpectedCounts;
    } else {
      throw DataError(noise.at("noise_map_from").where(), "unknown noise map rule", "\"" + from + "\"",
                      "\"noisy_counts\" or \"expected_counts\"");
    }
  }
  if (root.has("central_image")) {
    const io::JsonNode central = root.at("central_image");
    central.reject_unknown_keys({"radius_einstein_fraction", "noise_factor"});
    s.central_radius_einstein_fraction =
        central.number_or("radius_einstein_fraction", s.central_radius_einstein_fraction);
    s.central_noise_factor = central.number_or("noise_factor", s.central_noise_factor);
  }
  if (root.has("source")) {
    const io::JsonNode source = root.at("source");
    if (source.is_array()) {
      for (std::size_t i = 0; i < source.size(); ++i) s.source.push_back(profiles::parse_profile_spec(source.at(i), profiles::ProfileRole::kLight));
    } else {
      s.source.push_back(profiles::parse_profile_spec(source, profiles::ProfileRole::kLight));
    }
    for (std::size_t i = 0; i < s.source.size(); ++i) {
      if (!profiles::Registry::instance().require(s.source[i].type, source.where()).make_light) {
        throw DataError(source.where(), "not a light profile", "\"" + s.source[i].type + "\"",
                        "a light profile type");
      }
    }
  }
  s.validate(root.file());
  return s;
}

void SimulationSettings::validate(const std::string& file) const {
  auto positive = [&](double value, const std::string& key, const std::string& unit) {
    if (!std::isfinite(value) || !(value > 0)) {
      throw InputError(Location{file, key}, "must be positive", core::to_string_exact(value), "> 0 " + unit);
    }
  };
  auto non_negative = [&](double value, const std::string& key) {
    if (!std::isfinite(value) || value < 0) {
      throw InputError(Location{file, key}, "must not be negative", core::to_string_exact(value), ">= 0");
    }
  };
  positive(pixel_scale, "image.pixel_scale", "arcsec");
  if (sub_grid < 1 || sub_grid > 64) {
    throw InputError(Location{file, "image.sub_grid"}, "sub-grid size out of range", std::to_string(sub_grid), "1 to 64");
  }
  if (search_sub_grid < 1 || search_sub_grid > 64) {
    throw InputError(Location{file, "image.search_sub_grid"}, "sub-grid size out of range",
                     std::to_string(search_sub_grid), "1 to 64");
  }
  if (size < 0 || size > 20000) {
    throw InputError(Location{file, "image.size"}, "image size out of range", std::to_string(size),
                     "0 (automatic) or a pixel count up to 20000");
  }
  non_negative(min_half_width, "image.min_half_width");
  non_negative(margin, "image.margin");
  positive(extent_snr, "image.extent_snr", "");
  positive(search_half_width, "image.search_half_width", "arcsec");
  positive(psf.sigma_arcsec, "psf.sigma", "arcsec");
  if (!std::isfinite(psf.half_width_sigmas) || psf.half_width_sigmas < 1) {
    throw InputError(Location{file, "psf.half_width_sigmas"}, "PSF half-width too small",
                     core::to_string_exact(psf.half_width_sigmas), ">= 1");
  }
  positive(noise.exposure_time_s, "noise.exposure_time", "s");
  non_negative(noise.sky_e_per_pix_per_s, "noise.sky");
  non_negative(peak_snr, "noise.peak_snr");
  non_negative(central_radius_einstein_fraction, "central_image.radius_einstein_fraction");
  if (!std::isfinite(central_noise_factor) || central_noise_factor < 1) {
    throw InputError(Location{file, "central_image.noise_factor"}, "noise factor must be at least 1",
                     core::to_string_exact(central_noise_factor), ">= 1");
  }
}

io::Json SimulationSettings::to_json() const {
  io::Json out = io::make_document(kSimulationSettingsSchema, 1);
  io::Json source_list = io::Json::array();
  for (const auto& spec : source) source_list.push_back(profiles::spec_to_json(spec));
  out["source"] = source_list;
  out["image"] = {{"pixel_scale", pixel_scale}, {"sub_grid", sub_grid}, {"size", size},
                  {"min_half_width", min_half_width}, {"margin", margin}, {"extent_snr", extent_snr},
                  {"search_half_width", search_half_width}, {"search_sub_grid", search_sub_grid}};
  out["psf"] = {{"sigma", psf.sigma_arcsec}, {"half_width_sigmas", psf.half_width_sigmas}};
  out["noise"] = {{"exposure_time", noise.exposure_time_s}, {"sky", noise.sky_e_per_pix_per_s},
                  {"peak_snr", peak_snr}, {"noise_map_from", noise_map_name(noise.noise_map_from)}};
  out["central_image"] = {{"radius_einstein_fraction", central_radius_einstein_fraction},
                          {"noise_factor", central_noise_factor}};
  return out;
}

std::vector<InjectedSubhalo> injected_subhaloes(const io::JsonNode& truth) {
  std::vector<InjectedSubhalo> found;
  const io::JsonNode mass = truth.at("model").at("mass");
  for (std::size_t i = 0; i < mass.size(); ++i) {
    const io::JsonNode entry = mass.at(i);
    if (entry.string_or("type", "") != "nfw_m200" || entry.string_or("name", "").rfind("subhalo", 0) != 0) continue;
    const auto centre = entry.at("centre").numbers();
    if (centre.size() != 2) {
      throw DataError(Location{truth.file(), entry.path() + ".centre"}, "centre must be [x, y]",
                      std::to_string(centre.size()) + " numbers");
    }
    found.push_back({entry.at("name").string(), centre[0], centre[1], entry.at("m200").number()});
  }
  return found;
}

std::optional<InjectedSubhalo> nearest_injected_subhalo(const io::JsonNode& truth, double x, double y) {
  std::optional<InjectedSubhalo> nearest;
  double nearest_distance = std::numeric_limits<double>::infinity();
  for (const auto& subhalo : injected_subhaloes(truth)) {
    const double distance = std::hypot(subhalo.centre_x - x, subhalo.centre_y - y);
    if (distance < nearest_distance) {
      nearest_distance = distance;
      nearest = subhalo;
    }
  }
  return nearest;
}

SubhaloChoice subhalo_from_datasets(const io::JsonNode& root, const std::string& projection,
                                    const std::string& dataset) {
  if (!root.is_object()) throw DataError(root.where(), "not a JSON object", io::json_type_name(root.raw()));
  const std::string schema = root.at("schema").string();
  const std::int64_t version = root.at("version").integer();
  if (schema != "sublens/datasets" || version != 1) {
    throw DataError(Location{root.file(), "schema"}, "wrong schema or version",
                    "\"" + schema + "\" version " + std::to_string(version), "\"sublens/datasets\" version 1");
  }
  auto pick = [](const io::JsonNode& table, const std::string& name) {
    if (!table.has(name)) {
      std::string known;
      for (const auto& key : table.keys()) known += (known.empty() ? "" : ", ") + key;
      throw DataError(Location{table.file(), table.path() + "." + name}, "unknown name", "\"" + name + "\"",
                      "one of " + known);
    }
    return table.at(name);
  };
  SubhaloChoice choice;
  const io::JsonNode entry = pick(root.at("datasets"), dataset);
  const io::JsonNode m200 = entry.at("subhalo_m200");
  if (m200.raw().is_null()) return choice;
  choice.m200 = m200.number();
  const auto centre = pick(root.at("projections"), projection).at("subhalo_centre").numbers();
  if (centre.size() != 2) {
    throw DataError(Location{root.file(), "projections." + projection + ".subhalo_centre"},
                    "centre must be [x, y]", std::to_string(centre.size()) + " numbers");
  }
  choice.centre_x = centre[0];
  choice.centre_y = centre[1];
  return choice;
}

Simulation simulate(const lensing::LensModel& lens_in, const SimulationSettings& s, std::uint64_t seed,
                    int threads) {
  s.validate("settings");
  const bool source_from_model = lens_in.has_source();
  if (!source_from_model && s.source.empty()) {
    throw DataError(Location{"model", "source"}, "no source to lens",
                    "neither the model nor the settings have one", "a light profile");
  }
  lensing::LensModel lens = source_from_model ? lens_in : lens_in.with_source(s.source);
  // Every ray lies within the (search or final) image's half-diagonal: the same deflection
  // window the imaging likelihood gives its model, so the data are made by the profiles a fit
  // uses (for the elliptical NFW the exact series, not the 30-Gaussian decomposition).
  const double field_half_width =
      std::max(s.size > 0 ? 0.5 * s.size * s.pixel_scale : 0.0, s.size == 0 ? s.search_half_width : 0.0);
  lens = lens.with_deflection_window(std::sqrt(2.0) * field_half_width + s.pixel_scale);
  lensing::RayTracingSettings tracing;
  tracing.threads = threads;
  tracing.min_rays_per_thread = 50000;  // simulate traces 1e5-1e6 rays once: worth 2 threads

  const double h = s.pixel_scale;
  const double peak_target = s.peak_snr > 0 ? intensity_for_signal_to_noise(s.peak_snr, s.noise) : 0.0;
  const double arc_level = intensity_for_signal_to_noise(s.extent_snr, s.noise);

  // Step 2: the field from a search image (no PSF).
  int size = s.size;
  double farthest_arc = 0;
  bool search_truncated = false;
  if (size == 0) {
    const int search_n = 2 * static_cast<int>(std::ceil(s.search_half_width / h));
    const lensing::ImageShape search_shape{search_n, search_n, h};
    const lensing::Tracer search(lens, lensing::ImageGrid::uniform(search_shape, s.search_sub_grid), tracing);
    const std::vector<double> image = search.image();
    const double peak = *std::max_element(image.begin(), image.end());
    if (!(peak > 0)) {
      throw DataError(Location{"model", "source"}, "the lensed source is not seen in the search field",
                      "peak " + core::to_string_exact(peak), "a source lensed inside +-" +
                          core::to_string_exact(s.search_half_width) + " arcsec");
    }
    const double scale = s.peak_snr > 0 ? peak_target / peak : 1.0;
    for (int p = 0; p < search_n * search_n; ++p) {
      if (image[p] * scale < arc_level) continue;
      const double x = io::pixel_offset(p % search_n, search_n, h);
      const double y = io::pixel_offset(p / search_n, search_n, h);
      farthest_arc = std::max({farthest_arc, std::abs(x) + 0.5 * h, std::abs(y) + 0.5 * h});
    }
    search_truncated = farthest_arc >= s.search_half_width - h;
    const double half_width = std::max(farthest_arc + s.margin, s.min_half_width);
    size = 2 * static_cast<int>(std::ceil(half_width / h - 1e-9));
  }

  // Step 3: padded field, 4x4 sub-grid, PSF.
  const Psf psf = Psf::gaussian(s.psf, h, Location{"settings", "psf.sigma"});
  const int pad_x = psf.half_size_x(), pad_y = psf.half_size_y();
  const lensing::ImageShape padded{size + 2 * pad_y, size + 2 * pad_x, h};
  const lensing::Tracer tracer(lens, lensing::ImageGrid::uniform(padded, s.sub_grid), tracing);
  const io::Image padded_image = tracer.grid().to_image(tracer.image());
  Mask interior = Mask::Constant(padded.ny, padded.nx, false);
  interior.block(pad_y, pad_x, size, size).setConstant(true);
  const Convolver convolver(interior, psf);
  std::vector<double> inside, outside;
  for (const int p : convolver.mask_pixels()) inside.push_back(padded_image.data()[p]);
  for (const int p : convolver.blurring_pixels()) outside.push_back(padded_image.data()[p]);
  io::Image noiseless(size, size);
  convolver.convolve(inside.data(), outside.data(), noiseless.data());

  // Step 4: scale the source to the peak S/N.
  Eigen::Index peak_index = 0;
  for (Eigen::Index i = 1; i < noiseless.size(); ++i) {
    if (noiseless.data()[i] > noiseless.data()[peak_index]) peak_index = i;
  }
  const double unscaled_peak = noiseless.data()[peak_index];
  double scale = 1.0;
  if (s.peak_snr > 0) {
    if (!(unscaled_peak > 0)) {
      throw DataError(Location{"model", "source"}, "the lensed source is not seen in the field",
                      "peak " + core::to_string_exact(unscaled_peak), "a positive image");
    }
    scale = peak_target / unscaled_peak;
    for (Eigen::Index i = 0; i < noiseless.size(); ++i) noiseless.data()[i] *= scale;
    lens = lens.with_source_scaled(scale);
  }
  const double peak_value = noiseless.data()[peak_index];

  // Step 5: noise.
  NoisyImage noisy = add_poisson_noise(noiseless, s.noise, seed);

  // Step 6: the central-image region.
  double centre_x = 0, centre_y = 0;
  for (const auto& spec : lens.mass_specs()) {
    if (spec.values.count("centre_x")) {
      centre_x = spec.values.at("centre_x");
      centre_y = spec.values.at("centre_y");
      break;
    }
  }
  const std::optional<double> theta_e = lensing::einstein_radius(lens, centre_x, centre_y);
  const double central_radius = theta_e ? s.central_radius_einstein_fraction * *theta_e : 0.0;
  Mask central = circular_mask(size, size, h, central_radius, centre_x, centre_y);
  if (central_radius <= 0) central.setConstant(false);
  int central_pixels = 0;
  for (Eigen::Index i = 0; i < central.size(); ++i) {
    if (central.data()[i]) {
      noisy.noise.data()[i] *= s.central_noise_factor;
      ++central_pixels;
    }
  }

  Simulation result;
  Dataset& d = result.dataset;
  d.data = noisy.data;
  d.noise = noisy.noise;
  d.psf = psf;
  d.noiseless = noiseless;
  d.central_region = central;
  d.pixel_scale = h;
  d.exposure_time = s.noise.exposure_time_s;
  d.sky_level = s.noise.sky_e_per_pix_per_s;
  d.z_lens = lens.context().z_lens;
  d.z_source = lens.context().z_source;
  result.model = lens;

  const int peak_ix = static_cast<int>(peak_index % size), peak_iy = static_cast<int>(peak_index / size);
  const double snr_expected = pixel_signal_to_noise(peak_value, s.noise);
  const double snr_realised = d.data.data()[peak_index] / d.noise.data()[peak_index];
  double realised_max = 0;
  for (Eigen::Index i = 0; i < d.data.size(); ++i) {
    if (!central.data()[i]) realised_max = std::max(realised_max, d.data.data()[i] / d.noise.data()[i]);
  }

  io::Json truth = io::make_document(kSimulationTruthSchema, 1);
  truth["seed"] = seed;
  truth["model"] = lens.has_specs() ? lens.to_json() : io::Json(nullptr);
  truth["source_from"] = source_from_model ? "model" : "settings";
  truth["settings"] = s.to_json();
  truth["image"] = {{"nx", size}, {"ny", size}, {"pixel_scale", h}, {"half_width", 0.5 * size * h},
                    {"farthest_arc", farthest_arc}, {"search_truncated", search_truncated},
                    {"sub_grid", s.sub_grid}};
  truth["psf"] = {{"sigma", s.psf.sigma_arcsec}, {"size", static_cast<int>(psf.kernel().cols())}};
  truth["source_scale_factor"] = scale;
  truth["peak"] = {{"pixel", {peak_ix, peak_iy}},
                   {"position", {io::pixel_offset(peak_ix, size, h), io::pixel_offset(peak_iy, size, h)}},
                   {"noiseless", peak_value},
                   {"snr_expected", snr_expected},
                   {"snr_realised", snr_realised},
                   {"snr_realised_max_outside_central", realised_max}};
  io::Json einstein = {{"definition", "radius of the circle about the lens centre within which the mean convergence is 1"},
                       {"centre", {centre_x, centre_y}}};
  einstein["value"] = theta_e ? io::Json(*theta_e) : io::Json(nullptr);
  // With a subhalo (a mass entry named "subhalo"), also the smooth lens's radius.
  if (lens.has_specs()) {
    std::vector<profiles::ProfileSpec> smooth;
    for (const auto& spec : lens.mass_specs()) {
      if (spec.name != "subhalo") smooth.push_back(spec);
    }
    if (smooth.size() != lens.mass_specs().size()) {
      const auto smooth_theta =
          lensing::einstein_radius(lensing::LensModel(lens.context(), smooth, {}), centre_x, centre_y);
      einstein["value_without_subhalo"] = smooth_theta ? io::Json(*smooth_theta) : io::Json(nullptr);
    }
  }
  truth["einstein_radius"] = einstein;
  truth["central_image"] = {{"rule", "noise multiplied by noise_factor within radius_einstein_fraction x einstein_radius of the lens centre"},
                            {"radius", central_radius}, {"pixels", central_pixels},
                            {"noise_factor", s.central_noise_factor}};
  result.truth = truth;
  return result;
}

}  // namespace sublens::imaging
