// The positions threshold against the isothermal sphere's analytic tracing: images at
// theta = +-theta_E + beta traced through a sphere of Einstein radius b land 2 |1 - b| apart
// (beta = theta - b theta / |theta|); and the likelihoods reject exactly the models it fails.
#include "model/positions.hpp"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "core/error.hpp"
#include "model/imaging_likelihood.hpp"
#include "model/mock_dataset.hpp"
#include "model/parameterisation.hpp"

namespace sublens::model {
namespace {

profiles::ProfileSpec sphere(double einstein_radius) {
  return {"power_law", profiles::ProfileRole::kMass, "lens",
          {{"centre_x", 0.0}, {"centre_y", 0.0}, {"q", 1.0}, {"phi", 0.0}, {"einstein_radius", einstein_radius},
           {"slope", 2.0}},
          {}};
}

// The two images of beta = (0.3, 0) behind a unit isothermal sphere.
PositionsThreshold sphere_images(double threshold) { return {{1.3, -0.7}, {0.0, 0.0}, threshold}; }

TEST(Positions, TracedSeparationIsTheIsothermalSpheresAnalyticOne) {
  const PositionsCheck check(sphere_images(0.15));
  const profiles::ProfileContext context;
  EXPECT_LT(check.max_separation(context, {sphere(1.0)}), 1e-9);
  for (double b : {0.9, 0.95, 1.2}) {
    EXPECT_NEAR(check.max_separation(context, {sphere(b)}), 2 * std::abs(1 - b), 1e-9) << "b = " << b;
  }
  EXPECT_TRUE(check.passes(context, {sphere(0.95)}));   // 0.1 apart
  EXPECT_FALSE(check.passes(context, {sphere(0.9)}));   // 0.2
  EXPECT_FALSE(check.passes(context, {sphere(1.2)}));   // 0.4
  EXPECT_EQ(check.rejections(), 2);
}

TEST(Positions, JsonRoundTripsAndBadInputIsNamed) {
  const PositionsThreshold positions = sphere_images(0.2);
  const io::Json json = positions.to_json();
  const PositionsThreshold back = PositionsThreshold::from_json(io::JsonNode(json, "p.json", "positions"));
  EXPECT_EQ(back.x, positions.x);
  EXPECT_EQ(back.y, positions.y);
  EXPECT_EQ(back.threshold, 0.2);
  // Each refusal names the file and the field at fault.
  auto refused = [](const char* text, const std::string& field) {
    const io::Json bad = io::Json::parse(text);
    try {
      PositionsThreshold::from_json(io::JsonNode(bad, "p.json", "positions"));
      ADD_FAILURE() << "accepted: " << text;
    } catch (const core::DataError& error) {
      const std::string what = error.what();
      EXPECT_NE(what.find("p.json"), std::string::npos) << what;
      EXPECT_NE(what.find("positions." + field), std::string::npos) << what;
    }
  };
  refused(R"({"x": [1.0], "y": [0.0], "threshold": 0.2})", "x");                          // one position
  refused(R"({"x": [1.0, -1.0], "y": [0.0], "threshold": 0.2})", "y");                    // y the shorter
  refused(R"({"x": [1.0, -1.0], "y": [0.0, 0.0], "threshold": 0})", "threshold");         // no threshold
  refused(R"({"x": [1.0, -1.0], "y": [0.0, 0.0], "threshold": 0.2, "radius": 1})", "radius");  // unknown key
  refused(R"({"x": [1.0, -1.0], "threshold": 0.2})", "y");                                // missing
}

TEST(Positions, LikelihoodSettingsCarryThemOnlyWhenSet) {
  LikelihoodSettings settings;
  EXPECT_FALSE(settings.to_json().contains("positions"));  // older results read the same
  settings.positions = sphere_images(0.2);
  const io::Json json = settings.to_json();
  const LikelihoodSettings back = LikelihoodSettings::from_json(io::JsonNode(json, "s.json", "likelihood"), false);
  EXPECT_EQ(back.positions.x, settings.positions.x);
  EXPECT_EQ(back.positions.threshold, 0.2);
}

TEST(Positions, ImagingLikelihoodRejectsExactlyTheModelsThatFailTheThreshold) {
  imaging::Simulation mock = testing::small_mock(11, 70);
  // The mock's lens with a free Einstein radius (truth 0.85).
  const auto document = io::parse_json(R"({"schema": "sublens/model", "version": 1,
    "redshifts": {"lens": 0.2, "source": 2.5},
    "mass": [{"type": "power_law", "centre": [0.01, -0.02], "q": 0.8, "phi": 40,
              "einstein_radius": {"uniform": [0.5, 1.2]}, "slope": 2.1},
             {"type": "shear", "gamma1": 0.02, "gamma2": -0.01}],
    "source": {"type": "cored_sersic", "centre": [0.08, -0.03], "q": 0.55, "phi": 30, "intensity": 2.0,
               "effective_radius": 0.11, "sersic_index": 2.0, "radius_break": 0.01}})", "free.json");
  const ModelParameterisation model = ModelParameterisation::from_json(io::JsonNode(document));
  LikelihoodSettings plain;
  plain.mask_radius = 1.5;
  LikelihoodSettings constrained = plain;
  constrained.positions = testing::source_centre_images(mock, 0.05);
  ASSERT_GE(constrained.positions.x.size(), 2u);
  const ImagingLikelihood without(mock.dataset, plain), with(mock.dataset, constrained);
  const double at_truth[] = {0.85}, far[] = {0.7};
  EXPECT_DOUBLE_EQ(with.log_likelihood(model, at_truth), without.log_likelihood(model, at_truth));
  EXPECT_TRUE(std::isfinite(without.log_likelihood(model, far)));
  EXPECT_EQ(with.log_likelihood(model, far), -std::numeric_limits<double>::infinity());
  EXPECT_EQ(with.positions_rejections(), 1);
  EXPECT_EQ(without.positions_rejections(), 0);
}

}  // namespace
}  // namespace sublens::model
