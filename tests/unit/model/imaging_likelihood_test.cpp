#include "model/imaging_likelihood.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "imaging/simulation.hpp"
#include "lensing/lens_model.hpp"
#include "model/mock_dataset.hpp"

namespace sublens::model {
namespace {

imaging::Simulation small_mock(std::uint64_t seed) { return testing::small_mock(seed, 70); }

TEST(ImagingLikelihood, NoiselessDataIsFitExactlyWithTheSimulationsSubGrid) {
  imaging::Simulation mock = small_mock(3);
  imaging::Dataset noiseless = mock.dataset;
  noiseless.data = *mock.dataset.noiseless;
  LikelihoodSettings settings;
  settings.mask_radius = 1.5;
  settings.sub_grid = 4;           // as simulate
  settings.blurring_sub_grid = 0;  // the ring too: simulate sub-grids the whole padded image
  const ImagingLikelihood likelihood(noiseless, settings);
  const auto images = likelihood.images(mock.model.context(), mock.model.mass_specs(), mock.model.source_specs());
  const double peak = images.model.abs().maxCoeff();
  EXPECT_LT(images.residual.abs().maxCoeff(), 1e-10 * peak);
  EXPECT_GT(images.pixels, 2000u);
}

TEST(ImagingLikelihood, ChiSquaredAtTheTruthIsTheNoiseAndPerturbationsLoseLikelihood) {
  imaging::Simulation mock = small_mock(5);
  LikelihoodSettings settings;
  settings.mask_radius = 1.5;
  settings.sub_grid = 4;
  const ImagingLikelihood likelihood(mock.dataset, settings);
  const auto& context = mock.model.context();
  auto mass = mock.model.mass_specs();
  const auto source = mock.model.source_specs();
  const auto images = likelihood.images(context, mass, source);
  const double n = static_cast<double>(images.pixels);
  // chi^2 / N of pure noise: 1 +- 3 sqrt(2 / N) (the central image's inflated noise only helps).
  EXPECT_NEAR(images.chi_squared / n, 1.0, 3.0 * std::sqrt(2.0 / n));
  const double at_truth = likelihood.log_likelihood(context, mass, source);
  EXPECT_NEAR(at_truth, images.log_likelihood, 1e-9 * std::abs(at_truth));
  mass[0].values["einstein_radius"] *= 1.01;
  EXPECT_LT(likelihood.log_likelihood(context, mass, source), at_truth - 10.0);
}

TEST(ImagingLikelihood, StellarMassToLightCacheEqualsDirectEvaluation) {
  imaging::Simulation mock = small_mock(7);
  const ImagingLikelihood likelihood(mock.dataset, LikelihoodSettings{});
  const auto& context = mock.model.context();
  const auto source = mock.model.source_specs();
  profiles::ProfileSpec stars{"cored_sersic", profiles::ProfileRole::kMass, "stars",
                              {{"centre_x", 0.0}, {"centre_y", 0.0}, {"q", 0.7}, {"phi", 20.0},
                               {"intensity", 0.5}, {"effective_radius", 0.6}, {"sersic_index", 1.5},
                               {"radius_break", 0.1}, {"gamma", 0.0}, {"alpha", 2.0}, {"mass_to_light", 1.0}},
                              {}};
  profiles::ProfileSpec shear = mock.model.mass_specs()[1];
  // First call fills the cache at Psi = 1; the second uses it at Psi = 1.1.
  const double at_one = likelihood.log_likelihood(context, {stars, shear}, source);
  stars.values["mass_to_light"] = 1.1;
  const double cached = likelihood.log_likelihood(context, {stars, shear}, source);
  // Direct: a fresh likelihood whose first call is at 1.1 (so its cache holds the 1.1 spec's key).
  profiles::ProfileSpec scaled = stars;
  scaled.values["intensity"] *= 1.1;
  scaled.values["mass_to_light"] = 1.0;
  const ImagingLikelihood fresh(mock.dataset, LikelihoodSettings{});
  const double direct = fresh.log_likelihood(context, {scaled, shear}, source);
  EXPECT_NE(at_one, cached);
  EXPECT_NEAR(cached, direct, 1e-8 * std::abs(direct));
}

}  // namespace
}  // namespace sublens::model

namespace sublens::model {
namespace {

TEST(ImagingLikelihood, BlurringRingAtOneByOneTracesFewerRaysAndBarelyMovesLnL) {
  imaging::Simulation mock = small_mock(3);
  LikelihoodSettings settings;
  EXPECT_EQ(settings.blurring_sub_grid, 1);  // the default, as PyAutoArray's blurring grid
  settings.mask_radius = 1.5;
  settings.blurring_sub_grid = 0;  // the ring at the mask's 2x2
  const ImagingLikelihood standard(mock.dataset, settings);
  settings.blurring_sub_grid = 1;
  const ImagingLikelihood ring(mock.dataset, settings);
  // The mask's rays unchanged (2x2), the ring's one per pixel instead of four.
  const std::size_t ring_pixels = (standard.ray_count() - 4 * standard.pixel_count()) / 4;
  EXPECT_EQ(ring.ray_count(), 4 * standard.pixel_count() + ring_pixels);
  const auto& context = mock.model.context();
  const double a = standard.log_likelihood(context, mock.model.mass_specs(), mock.model.source_specs());
  const double b = ring.log_likelihood(context, mock.model.mass_specs(), mock.model.source_specs());
  EXPECT_NE(a, b);
  EXPECT_LT(std::abs(a - b), 1.0);  // the ring only reaches the mask through the PSF's wings
  // Written to JSON only when not the default, and read back; absent reads as the default.
  EXPECT_FALSE(settings.to_json().contains("blurring_sub_grid"));
  EXPECT_EQ(LikelihoodSettings::from_json(io::JsonNode(settings.to_json(), "settings.json", ""), false)
                .blurring_sub_grid,
            1);
  settings.blurring_sub_grid = 0;
  const io::Json json = settings.to_json();
  EXPECT_EQ(json.at("blurring_sub_grid"), 0);
  EXPECT_EQ(LikelihoodSettings::from_json(io::JsonNode(json, "settings.json", ""), false).blurring_sub_grid, 0);
}

}  // namespace
}  // namespace sublens::model
