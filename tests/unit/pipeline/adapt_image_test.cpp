// The adapt-image hand-over between pixelised searches (paper §3.2; notes/pyautolens.md §7
// search [3]): an earlier fit's MODEL image, read from its fit FITS with its checksum, gives
// the brightness mesh its KMeans centres and the adaptive regularisation its signal.
#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "core/error.hpp"
#include "io/atomic_output.hpp"
#include "io/fits.hpp"
#include "model/mock_dataset.hpp"
#include "model/pixelised_likelihood.hpp"
#include "pipeline/search.hpp"
#include "support/test_support.hpp"

namespace sublens::pipeline {
namespace {

model::ModelParameterisation brightness_model() {
  static std::vector<io::JsonDocument> keep;  // the parameterisation's JSON nodes must outlive it
  keep.push_back(io::parse_json(R"({"schema": "sublens/model", "version": 1,
    "redshifts": {"lens": 0.2, "source": 2.5},
    "mass": [{"type": "power_law", "centre": [0.01, -0.02], "q": 0.8, "phi": 40, "einstein_radius": 0.85, "slope": 2.1},
             {"type": "shear", "gamma1": 0.02, "gamma2": -0.01}],
    "source": {"type": "pixelised", "mesh": "brightness", "pixels": 60, "weight_floor": 0.0, "weight_power": 2.0,
               "regularisation": {"type": "adaptive", "inner": 0.5, "outer": 5.0, "signal_scale": 1.0}}})",
                                "adapt.json"));
  return model::ModelParameterisation::from_json(io::JsonNode(keep.back()));
}

// A fit FITS whose MODEL is a Gaussian blob at (bx, by) arcsec on the dataset's grid.
std::string write_blob_fit(const testing::ScratchDir& scratch, const std::string& search,
                           const imaging::Dataset& dataset, double bx, double by) {
  const int ny = dataset.ny(), nx = dataset.nx();
  io::Image model(ny, nx);
  for (int iy = 0; iy < ny; ++iy) {
    for (int ix = 0; ix < nx; ++ix) {
      const double x = (ix - (nx - 1) / 2.0) * dataset.pixel_scale;
      const double y = (iy - (ny - 1) / 2.0) * dataset.pixel_scale;
      model(iy, ix) = 3.0 * std::exp(-0.5 * (std::pow(x - bx, 2) + std::pow(y - by, 2)) / (0.2 * 0.2));
    }
  }
  const std::string path = scratch.file(search + ".fit.fits");
  io::AtomicOutput output(path);
  io::FitsWriter writer(output.temp_path(), io::Provenance{}, path);
  writer.add_image("MODEL", model, "e-/pix/s", dataset.pixel_scale);
  writer.close();
  output.commit();
  return path;
}

// Fraction of the mesh centres within `radius` of (bx, by).
double fraction_near(const inversion::Points& centres, double bx, double by, double radius) {
  int near = 0;
  for (int k = 0; k < centres.size(); ++k) near += std::hypot(centres.x[k] - bx, centres.y[k] - by) < radius;
  return static_cast<double>(near) / centres.size();
}

TEST(AdaptImage, BrightnessCentresConcentrateWhereTheHandedOverImageIsBright) {
  const testing::ScratchDir scratch;
  const imaging::Simulation mock = model::testing::small_mock(5, 60);
  const auto model = brightness_model();
  model::LikelihoodSettings settings;
  settings.mask_radius = 1.4;
  model::PixelisedLikelihood likelihood(mock.dataset, model, settings);
  // Without an adapt image the brightness mesh cannot be built: a clear error, not a crash.
  EXPECT_THROW(likelihood.mesh_centres(), core::InputError);
  EXPECT_THROW(configure_likelihood_from_result(likelihood, io::JsonNode(io::Json::object(), "r.json")),
               core::InputError);

  write_blob_fit(scratch, "earlier", mock.dataset, 0.6, 0.4);
  const AdaptImage adapt = read_adapt_image("earlier", scratch.path().string());
  EXPECT_EQ(adapt.sha256, io::sha256_of_file(scratch.file("earlier.fit.fits")));
  configure_likelihood(likelihood, adapt);
  const inversion::Points first = likelihood.mesh_centres();
  ASSERT_EQ(first.size(), 60);
  // The blob (sigma 0.2") covers ~4% of the 1.4" mask within 0.4"; weights ~ blob^2 put most
  // clusters there.
  const double area_fraction = std::pow(0.4 / 1.4, 2);
  EXPECT_GT(fraction_near(first, 0.6, 0.4, 0.4), 5 * area_fraction);
  // The floored image went in (values >= 1% of the maximum).
  const auto& handed = likelihood.adapt_image();
  ASSERT_EQ(static_cast<int>(handed.size()), likelihood.problem().pixel_count());
  const double peak = *std::max_element(handed.begin(), handed.end());
  EXPECT_GE(*std::min_element(handed.begin(), handed.end()), 0.01 * peak * (1 - 1e-12));

  // Another earlier fit, bright elsewhere, moves the mesh and changes the evidence.
  const double theta_none[1] = {0};
  const double before = likelihood.log_likelihood(model, theta_none);
  write_blob_fit(scratch, "other", mock.dataset, -0.6, -0.5);
  configure_likelihood(likelihood, read_adapt_image("other", scratch.path().string()));
  const inversion::Points second = likelihood.mesh_centres();
  EXPECT_GT(fraction_near(second, -0.6, -0.5, 0.4), 5 * area_fraction);
  EXPECT_LT(fraction_near(second, 0.6, 0.4, 0.4), area_fraction);
  const double after = likelihood.log_likelihood(model, theta_none);
  ASSERT_TRUE(std::isfinite(before));
  ASSERT_TRUE(std::isfinite(after));
  EXPECT_GT(std::abs(after - before), 1.0);
}

TEST(AdaptImage, ResultEntryRebuildsTheSameLikelihoodAndRefusesAChangedFile) {
  const testing::ScratchDir scratch;
  const imaging::Simulation mock = model::testing::small_mock(6, 60);
  const auto model = brightness_model();
  model::LikelihoodSettings settings;
  settings.mask_radius = 1.4;
  write_blob_fit(scratch, "earlier", mock.dataset, 0.5, -0.3);
  const AdaptImage adapt = read_adapt_image("earlier", scratch.path().string());
  io::Json result = io::Json::object();
  result["adapt_image"] = adapt.to_json();
  const std::string result_path = scratch.file("smooth.json");
  io::write_json(result_path, result);

  model::PixelisedLikelihood direct(mock.dataset, model, settings);
  configure_likelihood(direct, adapt);
  model::PixelisedLikelihood rebuilt(mock.dataset, model, settings);
  const auto document = io::read_json(result_path);
  configure_likelihood_from_result(rebuilt, io::JsonNode(document));
  const double none[1] = {0};
  EXPECT_EQ(direct.log_likelihood(model, none), rebuilt.log_likelihood(model, none));
  EXPECT_EQ(direct.mesh_centres().x, rebuilt.mesh_centres().x);

  // The earlier fit is redone (another image): the checksum no longer matches.
  write_blob_fit(scratch, "earlier", mock.dataset, -0.5, 0.3);
  model::PixelisedLikelihood stale(mock.dataset, model, settings);
  try {
    configure_likelihood_from_result(stale, io::JsonNode(document));
    FAIL() << "a changed adapt-image file was accepted";
  } catch (const core::DataError& error) {
    EXPECT_NE(std::string(error.what()).find("adapt_image.sha256"), std::string::npos) << error.what();
  }
  // A missing file names the entry.
  std::filesystem::remove(scratch.file("earlier.fit.fits"));
  EXPECT_THROW(configure_likelihood_from_result(stale, io::JsonNode(document)), core::InputError);
}

}  // namespace
}  // namespace sublens::pipeline
