#include "pipeline/pipeline.hpp"

#include <gtest/gtest.h>

#include "model/parameterisation.hpp"

#include "core/error.hpp"
#include "support/test_support.hpp"

namespace sublens::pipeline {
namespace {

TEST(Pipeline, ReadsTheShippedParametricPipelines) {
  for (const char* name : {"parametric-ebpl.json", "parametric-decomposed.json"}) {
    const Pipeline pipeline = Pipeline::read(std::string("experiments/pipelines/") + name);
    ASSERT_EQ(pipeline.searches.size(), 2u) << name;
    EXPECT_EQ(pipeline.searches[0].sampling.live_points, 50);
    EXPECT_EQ(pipeline.searches[1].sampling.slices_per_dimension, 1.0);
    EXPECT_EQ(pipeline.searches[1].priors_from, "source_parametric");
    EXPECT_EQ(pipeline.likelihood["mask_radius"].get<double>(), 3.0);
  }
}

TEST(Pipeline, RejectsForwardPriorReferencesAndDuplicates) {
  auto parse = [](const std::string& text) {
    return Pipeline::from_json(io::parse_json(text, "p.json"));
  };
  EXPECT_THROW(parse(R"({"schema": "sublens/pipeline", "version": 1, "searches": [
      {"name": "a", "model": {}, "priors_from": "b"}, {"name": "b", "model": {}}]})"),
               core::DataError);
  EXPECT_THROW(parse(R"({"schema": "sublens/pipeline", "version": 1, "searches": [
      {"name": "a", "model": {}}, {"name": "a", "model": {}}]})"),
               core::DataError);
  EXPECT_THROW(parse(R"({"schema": "sublens/pipeline", "version": 1, "searches": []})"), core::DataError);
  EXPECT_THROW(parse(R"({"schema": "sublens/pipeline", "version": 1, "searches": [
      {"name": "a", "model": {}, "sampler": {"live_points": 1}}]})"),
               core::DataError);
  EXPECT_THROW(parse(R"({"schema": "sublens/pipeline", "version": 1, "searches": [
      {"name": "a", "model": {}, "sampler": {"slices_per_dimension": -1}}]})"),
               core::DataError);
  const Pipeline ok = parse(R"({"schema": "sublens/pipeline", "version": 1, "searches": [
      {"name": "a", "model": {}, "sampler": {"slices_per_dimension": 1.5}}]})");
  EXPECT_EQ(ok.searches[0].sampling.slices_per_dimension, 1.5);
}

TEST(Pipeline, StellarPlaceholderBecomesSharedMassToLight) {
  const io::Json model = io::Json::parse(R"({"mass": [
      {"type": "stellar", "name": "stars", "mass_to_light": {"uniform": [0.8, 1.2]}},
      {"type": "shear", "gamma1": 0.0, "gamma2": 0.0}]})");
  const io::JsonDocument light = io::parse_json(R"({"mass": [
      {"type": "cored_sersic", "intensity": 0.44}, {"type": "cored_sersic", "intensity": 0.6},
      {"type": "cored_sersic", "intensity": 0.31}]})", "light.json");
  ASSERT_TRUE(has_stellar_placeholder(model));
  const io::Json out = expand_stellar(model, io::JsonNode(light));
  ASSERT_EQ(out["mass"].size(), 4u);
  EXPECT_EQ(out["mass"][0]["name"], "stars");
  EXPECT_TRUE(out["mass"][0]["mass_to_light"].contains("uniform"));
  EXPECT_EQ(out["mass"][2]["mass_to_light"]["same_as"], "stars.mass_to_light");
  EXPECT_EQ(out["mass"][3]["type"], "shear");
  EXPECT_FALSE(has_stellar_placeholder(out));
}

TEST(Pipeline, StellarPlaceholderTakesAnMgeOfTheLight) {
  // mge-fit's output as the stars: one profile with its own free Psi; other types are refused.
  const io::Json model = io::Json::parse(R"({"schema": "sublens/model", "version": 1,
      "redshifts": {"lens": 0.2, "source": 2.5}, "mass": [
      {"type": "stellar", "name": "stars", "mass_to_light": {"uniform": [0.8, 1.2]}}]})");
  const io::JsonDocument light = io::parse_json(R"({"mass": [{"type": "mge", "centre": [0.0, 0.0],
      "gaussians": [{"kappa0": 1.0, "sigma": 0.1, "q": 0.8, "phi": 10.0},
                    {"kappa0": 0.2, "sigma": 0.5, "q": 0.6, "phi": -20.0}]}]})", "mge-stars.json");
  const io::Json out = expand_stellar(model, io::JsonNode(light));
  ASSERT_EQ(out["mass"].size(), 1u);
  const auto parameterisation = model::ModelParameterisation::from_json(io::JsonNode(out, "model.json", ""));
  ASSERT_EQ(parameterisation.free_parameters().size(), 1u);
  EXPECT_EQ(parameterisation.free_parameters()[0].name, "stars.mass_to_light");
  std::vector<profiles::ProfileSpec> mass;
  const double psi = 1.1;
  parameterisation.mass_instance(&psi, mass);
  EXPECT_DOUBLE_EQ(mass[0].values.at("mass_to_light"), 1.1);
  const io::JsonDocument bad = io::parse_json(R"({"mass": [{"type": "sie", "einstein_radius": 1.0}]})", "x.json");
  EXPECT_THROW(expand_stellar(model, io::JsonNode(bad)), core::DataError);
}

}  // namespace
}  // namespace sublens::pipeline
