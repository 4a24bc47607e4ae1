#include "model/pixelised_likelihood.hpp"

#include <cmath>
#include <thread>

#include <gtest/gtest.h>

#include "core/error.hpp"
#include "imaging/simulation.hpp"
#include "lensing/lens_model.hpp"
#include "model/mock_dataset.hpp"

namespace sublens::model {
namespace {

constexpr double kTrueEinsteinRadius = 0.85;

imaging::Simulation small_mock(std::uint64_t seed) { return testing::small_mock(seed, 60); }

// The fitted model: the mock's mass with the Einstein radius free, a magnification mesh and
// a free constant regularisation coefficient. theta = [einstein_radius, coefficient].
ModelParameterisation fit_model(const std::string& regularisation) {
  const std::string text = R"({"schema": "sublens/model", "version": 1,
    "redshifts": {"lens": 0.2, "source": 2.5},
    "mass": [{"type": "power_law", "centre": [0.01, -0.02], "q": 0.8, "phi": 40,
              "einstein_radius": {"uniform": [0.5, 1.5]}, "slope": 2.1},
             {"type": "shear", "gamma1": 0.02, "gamma2": -0.01}],
    "source": {"type": "pixelised", "mesh": "magnification", "mesh_shape": [14, 14],
               "regularisation": )" + regularisation + "}}";
  static std::vector<io::JsonDocument> keep;  // the parameterisation's JSON nodes must outlive it
  keep.push_back(io::parse_json(text, "fit.json"));
  return ModelParameterisation::from_json(io::JsonNode(keep.back()));
}

LikelihoodSettings small_mask() {
  LikelihoodSettings settings;
  settings.mask_radius = 1.4;
  return settings;
}

TEST(PixelisedLikelihood, SourceEntryPriorsBecomeExtraParametersAfterTheModels) {
  const imaging::Simulation mock = small_mock(11);
  const ModelParameterisation model = fit_model(R"({"type": "constant", "coefficient": {"log_uniform": [0.01, 100]}})");
  const PixelisedLikelihood likelihood(mock.dataset, model, small_mask());
  ASSERT_EQ(likelihood.model_parameter_count(), 1u);
  const auto names = likelihood.names(model);
  ASSERT_EQ(names.size(), 2u);
  EXPECT_EQ(names[0], "mass[0].einstein_radius");
  EXPECT_EQ(names[1], "source.regularisation.coefficient");
  EXPECT_EQ(likelihood.problem().sub_pixels_per_pixel(), 16);  // 4x4 inversion sub-grid (Table 1)
}

TEST(PixelisedLikelihood, EvidencePrefersTheTrueLensOverAPerturbedOne) {
  const imaging::Simulation mock = small_mock(12);
  const ModelParameterisation model = fit_model(R"({"type": "constant", "coefficient": {"log_uniform": [0.01, 100]}})");
  const PixelisedLikelihood likelihood(mock.dataset, model, small_mask());
  const double truth[] = {kTrueEinsteinRadius, 1.0};
  const double perturbed[] = {kTrueEinsteinRadius * 1.05, 1.0};
  const double at_truth = likelihood.log_likelihood(model, truth);
  const double off = likelihood.log_likelihood(model, perturbed);
  ASSERT_TRUE(std::isfinite(at_truth));
  ASSERT_TRUE(std::isfinite(off));
  EXPECT_GT(at_truth, off + 10.0);
  // The fit's images agree with the evidence it reports.
  const PixelisedFit fit = likelihood.fit(model, truth);
  EXPECT_DOUBLE_EQ(fit.images.log_likelihood, at_truth);
  double chi2 = 0;
  for (Eigen::Index k = 0; k < fit.images.normalised_residual.size(); ++k) {
    chi2 += fit.images.normalised_residual.data()[k] * fit.images.normalised_residual.data()[k];
  }
  EXPECT_NEAR(chi2, fit.inversion.chi2, 1e-8 * chi2);
  // The reconstruction explains most of the lensed light: chi^2 well below that of a blank
  // model (sum (d / sigma)^2). A coarse 14 x 14 mesh on a compact source is not at the noise.
  const auto& image = likelihood.problem().image();
  double blank_chi2 = 0;
  for (std::size_t i = 0; i < image.data.size(); ++i) blank_chi2 += std::pow(image.data[i] / image.noise[i], 2);
  EXPECT_LT(chi2, 0.25 * blank_chi2);
}

// The per-thread tracing cache (mass-fixed searches): a repeated mass reuses the traced
// points, and neither another mass nor another likelihood object in the same thread (one on
// other data) ever gets them. Every value must equal a fresh object's, bit for bit.
TEST(PixelisedLikelihood, RepeatedMassReusesTheTracingAndNothingElseDoes) {
  const imaging::Simulation mock = small_mock(12), other_mock = small_mock(13);
  const ModelParameterisation model = fit_model(R"({"type": "constant", "coefficient": {"log_uniform": [0.01, 100]}})");
  const double truth[] = {kTrueEinsteinRadius, 1.0}, truth_other_coefficient[] = {kTrueEinsteinRadius, 3.0};
  const double perturbed[] = {kTrueEinsteinRadius * 1.05, 1.0};
  auto fresh = [&](const imaging::Simulation& data, const double* theta) {
    const PixelisedLikelihood once(data.dataset, model, small_mask());
    return once.log_likelihood(model, theta);
  };
  const double expected_truth = fresh(mock, truth), expected_coefficient = fresh(mock, truth_other_coefficient);
  const double expected_perturbed = fresh(mock, perturbed), expected_other = fresh(other_mock, truth);
  const PixelisedLikelihood likelihood(mock.dataset, model, small_mask());
  const PixelisedLikelihood other(other_mock.dataset, model, small_mask());
  EXPECT_EQ(likelihood.log_likelihood(model, truth), expected_truth);
  EXPECT_EQ(likelihood.log_likelihood(model, truth_other_coefficient), expected_coefficient);  // reused tracing
  EXPECT_EQ(likelihood.log_likelihood(model, truth), expected_truth);
  EXPECT_EQ(other.log_likelihood(model, truth), expected_other);  // same mass, other object
  EXPECT_EQ(likelihood.log_likelihood(model, truth), expected_truth);
  EXPECT_EQ(likelihood.log_likelihood(model, perturbed), expected_perturbed);
  EXPECT_EQ(likelihood.log_likelihood(model, truth), expected_truth);
  EXPECT_NE(expected_truth, expected_other);
  EXPECT_NE(expected_truth, expected_perturbed);
}

TEST(PixelisedLikelihood, RejectedPointsGiveMinusInfinityNotAThrow) {
  const imaging::Simulation mock = small_mock(13);
  const ModelParameterisation model = fit_model(R"({"type": "constant", "coefficient": {"uniform": [0, 10]}})");
  const PixelisedLikelihood likelihood(mock.dataset, model, small_mask());
  const double negative_coefficient[] = {kTrueEinsteinRadius, -1.0};
  EXPECT_EQ(likelihood.log_likelihood(model, negative_coefficient), -INFINITY);
  const double outside_limits[] = {-0.3, 1.0};  // a negative Einstein radius
  EXPECT_EQ(likelihood.log_likelihood(model, outside_limits), -INFINITY);
  // Blank data: the reconstruction is uniform, which the inversion rejects (NumericalError).
  imaging::Dataset blank = mock.dataset;
  blank.data.setZero();
  const PixelisedLikelihood blank_likelihood(blank, model, small_mask());
  const double truth[] = {kTrueEinsteinRadius, 1.0};
  EXPECT_THROW(blank_likelihood.fit(model, truth), core::NumericalError);
  EXPECT_EQ(blank_likelihood.log_likelihood(model, truth), -INFINITY);
  // The inversion's rejection is counted with its reason and parameters (for the search's
  // result); the out-of-limits points above are not inversion failures.
  EXPECT_EQ(likelihood.rejections().count, 0);
  const auto rejections = blank_likelihood.rejections();
  EXPECT_EQ(rejections.count, 1);
  EXPECT_FALSE(rejections.first_message.empty());
  EXPECT_EQ(rejections.first_theta, std::vector<double>(truth, truth + 2));
}

// The fitted model with an "interpolation" entry: theta = [einstein_radius].
ModelParameterisation interpolated_model(const std::string& interpolation) {
  static std::vector<io::JsonDocument> keep;
  keep.push_back(io::parse_json(R"({"schema": "sublens/model", "version": 1,
    "redshifts": {"lens": 0.2, "source": 2.5},
    "mass": [{"type": "power_law", "centre": [0.01, -0.02], "q": 0.8, "phi": 40,
              "einstein_radius": {"uniform": [0.5, 1.5]}, "slope": 2.1},
             {"type": "shear", "gamma1": 0.02, "gamma2": -0.01}],
    "source": {"type": "pixelised", "mesh": "magnification", "mesh_shape": [14, 14], "interpolation": ")" +
                                    interpolation + R"(", "regularisation": {"type": "constant", "coefficient": 1.0}}})",
                                "interpolated.json"));
  return ModelParameterisation::from_json(io::JsonNode(keep.back()));
}

TEST(PixelisedLikelihood, InterpolationEntrySelectsTheMapping) {
  const imaging::Simulation mock = small_mock(16);
  const ModelParameterisation nearest = interpolated_model("nearest_cell");
  const ModelParameterisation delaunay = interpolated_model("delaunay");
  const PixelisedLikelihood a(mock.dataset, nearest, small_mask());
  const PixelisedLikelihood b(mock.dataset, delaunay, small_mask());
  EXPECT_EQ(a.problem().settings().interpolation, inversion::Interpolation::kNearestCell);
  EXPECT_EQ(b.problem().settings().interpolation, inversion::Interpolation::kDelaunay);
  const double truth[] = {kTrueEinsteinRadius};
  const double za = a.log_likelihood(nearest, truth), zb = b.log_likelihood(delaunay, truth);
  ASSERT_TRUE(std::isfinite(za));
  ASSERT_TRUE(std::isfinite(zb));
  EXPECT_NE(za, zb);
  EXPECT_THROW(PixelisedLikelihood(mock.dataset, interpolated_model("bilinear"), small_mask()), core::DataError);
}

TEST(PixelisedLikelihood, InstanceJsonFixesTheFreeCoefficients) {
  const imaging::Simulation mock = small_mock(17);
  const ModelParameterisation model = fit_model(
      R"({"type": "adaptive", "inner": {"log_uniform": [0.01, 100]}, "outer": 3.0, "signal_scale": {"uniform": [0, 1]}})");
  const PixelisedLikelihood likelihood(mock.dataset, model, small_mask());
  const double extra[] = {0.7, 0.25};
  const io::Json fixed = likelihood.source().instance_json(model.source_json(), extra);
  EXPECT_EQ(fixed["regularisation"]["inner"].get<double>(), 0.7);
  EXPECT_EQ(fixed["regularisation"]["outer"].get<double>(), 3.0);
  EXPECT_EQ(fixed["regularisation"]["signal_scale"].get<double>(), 0.25);
  EXPECT_EQ(fixed["mesh_shape"], model.source_json()["mesh_shape"]);
  // Parsed again it has no free parameter left and gives the same regularisation.
  const PixelisedSourceSpec again = PixelisedSourceSpec::from_json(io::JsonNode(fixed, "fixed.json", "source"));
  EXPECT_TRUE(again.free_parameters.empty());
  EXPECT_TRUE(again.needs_adapt_image());
  EXPECT_FALSE(PixelisedSourceSpec::from_json(
                   io::JsonNode(io::Json::parse(R"({"type": "pixelised", "mesh": "magnification", "mesh_shape": [5, 5],
                     "regularisation": {"type": "constant", "coefficient": 1}})"), "m.json", "source"))
                   .needs_adapt_image());
}

TEST(PixelisedLikelihood, ConcurrentCallsAgreeWithSerialOnes) {
  const imaging::Simulation mock = small_mock(14);
  const ModelParameterisation model = fit_model(R"({"type": "constant", "coefficient": 2.0})");
  const PixelisedLikelihood likelihood(mock.dataset, model, small_mask());
  const double a[] = {0.84}, b[] = {0.87};
  const double serial_a = likelihood.log_likelihood(model, a), serial_b = likelihood.log_likelihood(model, b);
  double parallel_a = 0, parallel_b = 0;
  std::thread first([&] { parallel_a = likelihood.log_likelihood(model, a); });
  std::thread second([&] { parallel_b = likelihood.log_likelihood(model, b); });
  first.join();
  second.join();
  EXPECT_DOUBLE_EQ(parallel_a, serial_a);
  EXPECT_DOUBLE_EQ(parallel_b, serial_b);
  EXPECT_NE(serial_a, serial_b);
}

TEST(PixelisedLikelihood, MalformedSourceEntriesAreRefusedWithTheKey) {
  const imaging::Simulation mock = small_mock(15);
  EXPECT_THROW(PixelisedLikelihood(mock.dataset, fit_model(R"({"type": "smooth", "coefficient": 1})"), small_mask()),
               core::DataError);
  // A brightness mesh without an adapt image cannot be evaluated.
  const std::string text = R"({"schema": "sublens/model", "version": 1, "redshifts": {"lens": 0.2, "source": 2.5},
    "mass": [{"type": "sie", "centre": [0, 0], "q": 0.8, "phi": 40, "einstein_radius": {"uniform": [0.5, 1.5]}}],
    "source": {"type": "pixelised", "mesh": "brightness", "pixels": 50,
               "regularisation": {"type": "constant", "coefficient": 1}}})";
  const auto document = io::parse_json(text, "b.json");
  const ModelParameterisation model = ModelParameterisation::from_json(io::JsonNode(document));
  const PixelisedLikelihood likelihood(mock.dataset, model, small_mask());
  const double theta[] = {0.85};
  EXPECT_THROW(likelihood.fit(model, theta), core::InputError);
}

}  // namespace
}  // namespace sublens::model

namespace sublens::model {
namespace {

// The positions threshold (model/positions.hpp) on the pixelised likelihood: the images of
// the mock's source centre under its true lens pass at the truth, where the evidence is the
// unconstrained one bit for bit, and a far lens is rejected. On blank data every inversion
// fails (a uniform solution): the far lens is then turned away before its inversion (no
// inversion rejection counted), the passing lens reaches it (one counted).
TEST(PixelisedLikelihood, PositionsThresholdRejectsAFarLensBeforeTheInversion) {
  const imaging::Simulation mock = small_mock(14);
  const ModelParameterisation model = fit_model(R"({"type": "constant", "coefficient": {"log_uniform": [0.01, 100]}})");
  LikelihoodSettings constrained = small_mask();
  constrained.positions = testing::source_centre_images(mock, 0.05);
  ASSERT_GE(constrained.positions.x.size(), 2u);
  const PixelisedLikelihood without(mock.dataset, model, small_mask());
  const PixelisedLikelihood with(mock.dataset, model, constrained);
  const double truth_theta[] = {kTrueEinsteinRadius, 1.0}, far[] = {0.6, 1.0};
  EXPECT_EQ(with.log_likelihood(model, truth_theta), without.log_likelihood(model, truth_theta));
  EXPECT_TRUE(std::isfinite(without.log_likelihood(model, far)));
  EXPECT_EQ(with.log_likelihood(model, far), -INFINITY);
  EXPECT_EQ(with.positions_rejections(), 1);

  imaging::Dataset blank = mock.dataset;
  blank.data.setZero();
  const PixelisedLikelihood blank_with(blank, model, constrained);
  EXPECT_EQ(blank_with.log_likelihood(model, far), -INFINITY);
  EXPECT_EQ(blank_with.positions_rejections(), 1);
  EXPECT_EQ(blank_with.rejections().count, 0);  // never inverted
  EXPECT_EQ(blank_with.log_likelihood(model, truth_theta), -INFINITY);
  EXPECT_EQ(blank_with.positions_rejections(), 1);
  EXPECT_EQ(blank_with.rejections().count, 1);  // passed the threshold, failed the inversion
}

}  // namespace
}  // namespace sublens::model
