// Simulated imaging data as the paper's Table 1 (He et al. 2022 §2.3):
//  1. the lens model (any mass profiles, e.g. an MGE and an NFW subhalo) lenses the source
//     (a cored Sersic by default); each pixel is the mean of sub_grid x sub_grid rays (4x4);
//  2. the field: a square of 0.05" pixels holding every arc with margin. The arcs are found
//     on a coarser search image (search_sub_grid, no PSF) as the pixels whose expected S/N,
//     after the peak scaling of step 4, is at least extent_snr; the half-width is the
//     farthest of them plus `margin` arcsec, at least min_half_width, rounded up to an even
//     number of pixels (lens centre on a pixel corner, as PyAutoArray's even grids);
//  3. PSF: Gaussian of sigma 0.05", evaluated on the field padded by the kernel half-size
//     and convolved (so light from outside the field blurs in correctly), then cropped;
//  4. the source's intensity is scaled so the brightest pixel of the blurred image has an
//     expected-count S/N of peak_snr (80) at 8000 s on a sky of 0.1 e-/pix/s
//     (peak_snr <= 0 keeps the intensity as given);
//  5. Poisson noise (imaging/noise.hpp) with the seed; noise map from the noisy counts;
//  6. the central image is down-weighted, not masked: on the pixels within
//     radius_einstein_fraction x theta_E of the lens centre (theta_E: the radius within which
//     the mean convergence is 1, lensing/einstein_radius.hpp; the lens centre is that of the
//     first mass profile) the noise map is multiplied by noise_factor. The paper does not
//     give its rule; 0.3 theta_E stays well inside the arcs and covers the central image of
//     a cored lens. truth.json also gives theta_E without the mass entry named "subhalo".
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "imaging/dataset.hpp"
#include "imaging/noise.hpp"
#include "imaging/psf.hpp"
#include "io/json.hpp"
#include "lensing/lens_model.hpp"
#include "profiles/registry.hpp"

namespace sublens::imaging {

inline constexpr const char* kSimulationSettingsSchema = "sublens/simulate-settings";
inline constexpr const char* kSimulationTruthSchema = "sublens/simulation-truth";

struct SimulationSettings {
  // Image (Table 1).
  double pixel_scale = 0.05;
  int sub_grid = 4;
  int size = 0;                 // pixels per side; 0 = chosen from the arcs (step 2)
  double min_half_width = 2.5;  // arcsec (100x100 pixels at 0.05", PyAutoLens's usual field)
  double margin = 0.5;          // arcsec beyond the farthest arc pixel
  double extent_snr = 1.0;      // expected S/N that counts as "arc"
  double search_half_width = 5.0;  // arcsec, the search image
  int search_sub_grid = 2;
  GaussianPsfSettings psf;
  NoiseSettings noise;
  double peak_snr = 80.0;
  double central_radius_einstein_fraction = 0.3;
  double central_noise_factor = 1e4;
  // The source used when the model has none (Table 1's cored Sersic in table1.json).
  std::vector<profiles::ProfileSpec> source;

  // Reads a "sublens/simulate-settings" document; missing keys keep the defaults above.
  static SimulationSettings from_json(const io::JsonNode& root);
  io::Json to_json() const;
  // InputError naming `file`[key] for a value out of range (sigma <= 0, sub_grid < 1, ...).
  void validate(const std::string& file) const;
};

struct Simulation {
  Dataset dataset;
  lensing::LensModel model;  // with the scaled source
  io::Json truth;            // "sublens/simulation-truth" without provenance (the tool adds it)
};

// The subhalo of one dataset of experiments/datasets.json ("sublens/datasets" version 1):
//   {"projections": {"p1": {"subhalo_centre": [x, y]}, ...},
//    "datasets": {"smooth": {"subhalo_m200": null}, "m5e9": {"subhalo_m200": 5e9}, ...}}
// DataError naming the file and key for an unknown projection or dataset.
struct SubhaloChoice {
  std::optional<double> m200;  // none: no subhalo
  double centre_x = 0, centre_y = 0;
};
SubhaloChoice subhalo_from_datasets(const io::JsonNode& root, const std::string& projection,
                                    const std::string& dataset);

// The injected subhaloes of a truth document ("sublens/simulation-truth"): its model's
// nfw_m200 entries named "subhalo*" (simulate names the datasets.json one "subhalo"; an
// extra --lens file may add "subhalo2", ...), in the model's order. DataError naming the
// key for an entry without a centre or m200.
struct InjectedSubhalo {
  std::string name;
  double centre_x = 0, centre_y = 0;
  double m200 = 0;  // Msun
};
std::vector<InjectedSubhalo> injected_subhaloes(const io::JsonNode& truth);
// Of those, the one nearest (x, y); none when there is none.
std::optional<InjectedSubhalo> nearest_injected_subhalo(const io::JsonNode& truth, double x, double y);

Simulation simulate(const lensing::LensModel& lens, const SimulationSettings& settings,
                    std::uint64_t seed, int threads = 1);

}  // namespace sublens::imaging
