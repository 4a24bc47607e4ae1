#include "model/parameterisation.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "core/error.hpp"
#include "geometry/ellipse.hpp"

namespace sublens::model {
namespace {

const char* kModel = R"({"schema": "sublens/model", "version": 1,
  "redshifts": {"lens": 0.2, "source": 2.5},
  "mass": [{"type": "power_law", "name": "lens", "centre": [{"uniform": [-0.1, 0.1]}, 0.02],
            "e1": {"uniform": [-1, 1]}, "e2": {"uniform": [-1, 1]},
            "einstein_radius": {"uniform": [0.5, 1.5]}, "slope": 2.1},
           {"type": "shear", "gamma1": {"uniform": [-0.2, 0.2]}, "gamma2": 0.01}],
  "source": {"type": "sersic", "name": "source", "centre": [0.08, -0.03], "q": 0.55, "phi": 30,
             "intensity": {"log_uniform": [0.01, 100]}, "effective_radius": 0.11, "sersic_index": 2}})";

TEST(Parameterisation, FreeParametersNamedByProfileAndKey) {
  const auto document = io::parse_json(kModel, "m.json");
  const auto model = ModelParameterisation::from_json(io::JsonNode(document));
  const std::vector<std::string> expected = {"lens.centre_x", "lens.e1", "lens.e2", "lens.einstein_radius",
                                             "mass[1].gamma1", "source.intensity"};
  EXPECT_EQ(model.names(), expected);
  const double theta[] = {0.05, 0.1, -0.2, 1.2, 0.03, 4.0};
  std::vector<profiles::ProfileSpec> mass, source;
  ASSERT_TRUE(model.mass_instance(theta, mass));
  ASSERT_TRUE(model.source_instance(theta, source));
  ASSERT_EQ(mass.size(), 2u);
  EXPECT_DOUBLE_EQ(mass[0].values.at("centre_x"), 0.05);
  EXPECT_DOUBLE_EQ(mass[0].values.at("centre_y"), 0.02);
  EXPECT_DOUBLE_EQ(mass[0].values.at("einstein_radius"), 1.2);
  EXPECT_DOUBLE_EQ(mass[0].values.at("slope"), 2.1);
  // e1, e2 -> q, phi as the paper's convention.
  const auto qp = geometry::axis_ratio_angle_from_components(0.1, -0.2);
  EXPECT_NEAR(mass[0].values.at("q"), qp.q, 1e-15);
  EXPECT_NEAR(mass[0].values.at("phi"), qp.phi, 1e-12);
  EXPECT_EQ(mass[0].values.count("e1"), 0u);
  EXPECT_DOUBLE_EQ(mass[1].values.at("gamma1"), 0.03);
  EXPECT_DOUBLE_EQ(source[0].values.at("intensity"), 4.0);
  EXPECT_DOUBLE_EQ(source[0].values.at("q"), 0.55);
  // The instance JSON is a plain model every tool reads.
  const io::Json instance = model.instance_json(theta);
  EXPECT_EQ(instance["mass"][0]["name"], "lens");
  EXPECT_DOUBLE_EQ(instance["mass"][0]["einstein_radius"].get<double>(), 1.2);
}

TEST(Parameterisation, OutOfRangeValuesAreRejectedNotThrown) {
  const auto document = io::parse_json(kModel, "m.json");
  const auto model = ModelParameterisation::from_json(io::JsonNode(document));
  const double theta[] = {0.05, 0.1, -0.2, -1.0, 0.03, 4.0};  // negative Einstein radius
  std::vector<profiles::ProfileSpec> mass;
  std::string reason;
  EXPECT_FALSE(model.mass_instance(theta, mass, &reason));
  EXPECT_NE(reason.find("einstein_radius"), std::string::npos) << reason;
}

TEST(Parameterisation, BadModelsNameTheKey) {
  auto parse = [](const std::string& text) {
    const auto document = io::parse_json(text, "bad.json");
    return ModelParameterisation::from_json(io::JsonNode(document));
  };
  try {
    parse(R"({"mass": [{"type": "power_law", "einstein_radius": 1, "slope": "steep"}]})");
    FAIL();
  } catch (const core::DataError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.json[mass[0].slope]"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse(R"({"mass": [{"type": "no_such_profile"}]})"), core::DataError);
  EXPECT_THROW(parse(R"({"mass": [{"type": "sie", "einstein_radius": 1, "colour": 3}]})"), core::DataError);
  EXPECT_THROW(parse(R"({"mass": [{"type": "sie"}]})"), core::DataError);  // missing parameter
  EXPECT_THROW(parse(R"({"mass": [{"type": "sie", "name": "a", "einstein_radius": {"uniform": [0, 1]}},
                                  {"type": "sie", "name": "a", "einstein_radius": {"uniform": [0, 1]}}]})"),
               core::DataError);  // duplicate names
  EXPECT_THROW(parse(R"({"redshifts": {"lens": 1.0, "source": 0.5}, "mass": []})"), core::DataError);
  try {
    parse(R"({"cosmology": "Planck18", "mass": []})");
    FAIL();
  } catch (const core::DataError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.json[cosmology]: unknown cosmology; got 'Planck18'"), std::string::npos)
        << e.what();
  }
}

TEST(Parameterisation, SameAsTiesComponentsToOneParameter) {
  const auto document = io::parse_json(R"({"mass": [
      {"type": "cored_sersic", "name": "stars", "intensity": 0.44, "effective_radius": 0.65, "sersic_index": 1.44,
       "radius_break": 0.14, "q": 0.33, "phi": -62, "mass_to_light": {"uniform": [0.8, 1.2]}},
      {"type": "cored_sersic", "name": "stars_1", "intensity": 0.6, "effective_radius": 0.02, "sersic_index": 4.36,
       "radius_break": 0.27, "q": 0.82, "phi": -59, "mass_to_light": {"same_as": "stars.mass_to_light"}}]})", "d.json");
  const auto model = ModelParameterisation::from_json(io::JsonNode(document));
  ASSERT_EQ(model.free_parameters().size(), 1u);
  const double theta[] = {1.1};
  std::vector<profiles::ProfileSpec> mass;
  ASSERT_TRUE(model.mass_instance(theta, mass));
  EXPECT_DOUBLE_EQ(mass[0].values.at("mass_to_light"), 1.1);
  EXPECT_DOUBLE_EQ(mass[1].values.at("mass_to_light"), 1.1);
}

}  // namespace
}  // namespace sublens::model
